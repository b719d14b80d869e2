//! The particles' outputs: `particles.csv` rows at the output interval, and a VTK
//! PolyData point file (`.vtp`, ASCII) per snapshot with radius, velocity, angular
//! velocity and id, which ParaView shows with its Point Gaussian representation or a
//! Glyph filter (sphere, scaled by `radius`).

use std::io::Write;
use std::path::Path;

use crate::particles::Particle;

/// The column names of `particles.csv`.
pub const HEADER: [&str; 17] = [
    "t", "id", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "fx", "fy", "fz", "tx", "ty",
    "tz",
];

/// One row per particle at time t; (force, torque) the last hydrodynamic ones.
pub fn write_rows<W: Write>(
    w: &mut csv::Writer<W>,
    t: f64,
    particles: &[Particle],
) -> csv::Result<()> {
    for p in particles {
        let mut rec = vec![format!("{t:.6e}"), p.id.to_string()];
        for v in [
            p.position,
            p.velocity,
            p.angular_velocity,
            p.external_force,
            p.external_torque,
        ] {
            rec.extend(v.iter().map(|x| format!("{x:.6e}")));
        }
        w.write_record(&rec)?;
    }
    Ok(())
}

/// Reads `particles.csv` back as frames (time, particles) of spheres of radius `radius`
/// and density `density`; none when the file does not exist (a clean run).
pub fn read_frames(
    path: &Path,
    radius: f64,
    density: f64,
) -> anyhow::Result<Vec<(f64, Vec<Particle>)>> {
    if !super::is_present(path)? {
        return Ok(Vec::new());
    }
    let mut rd = csv::Reader::from_path(path)?;
    let mut frames: Vec<(f64, Vec<Particle>)> = Vec::new();
    for rec in rd.records() {
        let rec = rec?;
        let v = |k: usize| -> anyhow::Result<f64> { Ok(rec[k].parse()?) };
        let t = v(0)?;
        let p = Particle::new(
            rec[1].parse()?,
            radius,
            density,
            [v(2)?, v(3)?, v(4)?],
            [v(5)?, v(6)?, v(7)?],
        );
        match frames.last_mut() {
            Some((ft, ps)) if *ft == t => ps.push(p),
            _ => frames.push((t, vec![p])),
        }
    }
    Ok(frames)
}

/// Writes the particles as VTK PolyData points (written to a temporary file, then renamed).
pub fn write_points(path: &Path, particles: &[Particle]) -> std::io::Result<()> {
    let n = particles.len();
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <PolyData>\n");
    s.push_str(&format!(
        "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
    ));
    let vector = |s: &mut String, name: &str, f: &dyn Fn(&Particle) -> [f64; 3]| {
        s.push_str(&format!(
            "        <DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">\n"
        ));
        for p in particles {
            let v = f(p);
            s.push_str(&format!("{:e} {:e} {:e}\n", v[0], v[1], v[2]));
        }
        s.push_str("        </DataArray>\n");
    };
    s.push_str("      <Points>\n");
    vector(&mut s, "position", &|p| p.position);
    s.push_str("      </Points>\n      <PointData Scalars=\"radius\">\n");
    s.push_str("        <DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n");
    for p in particles {
        s.push_str(&format!("{:e}\n", p.radius));
    }
    s.push_str("        </DataArray>\n");
    s.push_str("        <DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n");
    for p in particles {
        s.push_str(&format!("{}\n", p.id));
    }
    s.push_str("        </DataArray>\n");
    vector(&mut s, "velocity", &|p| p.velocity);
    vector(&mut s, "angular_velocity", &|p| p.angular_velocity);
    s.push_str("      </PointData>\n      <Verts>\n");
    s.push_str("        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for i in 0..n {
        s.push_str(&format!("{i}\n"));
    }
    s.push_str("        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for i in 0..n {
        s.push_str(&format!("{}\n", i + 1));
    }
    s.push_str("        </DataArray>\n      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
    let tmp = path.with_extension("vtp.tmp");
    std::fs::write(&tmp, s)?;
    std::fs::rename(tmp, path)
}
