//! VTK XML image data (`.vti`) with cell data, raw appended binary (little-endian Float32,
//! UInt64 block headers), and `.pvd` collections that ParaView opens as a time series.
//!
//! Written here rather than with `vtkio`: its last stable release (0.6) is years old and
//! the 0.7 line is still a release candidate; this format needs ~60 lines.

use std::io::Write;
use std::path::Path;

use crate::grid::Grid;

/// One cell-data array: name, components (1 or 3), values interleaved by component.
pub struct CellArray<'a> {
    pub name: &'a str,
    pub components: usize,
    pub values: Vec<f32>,
}

/// Writes `path` as ImageData over the grid's cells (origin 0, spacing h, extents in points).
pub fn write_image_data(path: &Path, g: &Grid, arrays: &[CellArray]) -> std::io::Result<()> {
    let mut header = String::new();
    header.push_str("<?xml version=\"1.0\"?>\n");
    header.push_str(
        "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
    );
    header.push_str(&format!(
        "  <ImageData WholeExtent=\"0 {} 0 {} 0 {}\" Origin=\"0 0 0\" Spacing=\"{:e} {:e} {:e}\">\n",
        g.nx, g.ny, g.nz, g.h, g.h, g.h
    ));
    header.push_str(&format!(
        "    <Piece Extent=\"0 {} 0 {} 0 {}\">\n      <CellData>\n",
        g.nx, g.ny, g.nz
    ));
    let mut offset = 0usize;
    for a in arrays {
        assert_eq!(a.values.len(), a.components * g.cells(), "array {}", a.name);
        header.push_str(&format!(
            "        <DataArray type=\"Float32\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" offset=\"{}\"/>\n",
            a.name, a.components, offset
        ));
        offset += 8 + 4 * a.values.len();
    }
    header.push_str("      </CellData>\n    </Piece>\n  </ImageData>\n");
    header.push_str("  <AppendedData encoding=\"raw\">\n   _");
    let tmp = path.with_extension("vti.tmp");
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        f.write_all(header.as_bytes())?;
        for a in arrays {
            f.write_all(&((4 * a.values.len()) as u64).to_le_bytes())?;
            for v in &a.values {
                f.write_all(&v.to_le_bytes())?;
            }
        }
        f.write_all(b"\n  </AppendedData>\n</VTKFile>\n")?;
        f.flush()?;
    }
    std::fs::rename(tmp, path)
}

/// VTK cell ordering is x fastest; the grid's is z fastest. Reorders a cell array.
pub fn to_vtk_order(
    g: &Grid,
    values: impl Fn(usize, usize, usize) -> [f32; 3],
    components: usize,
) -> Vec<f32> {
    let mut out = Vec::with_capacity(components * g.cells());
    for k in 0..g.nz {
        for j in 0..g.ny {
            for i in 0..g.nx {
                let v = values(i, j, k);
                out.extend_from_slice(&v[..components]);
            }
        }
    }
    out
}

/// Writes a `.pvd` collection of (time, relative file name): one part.
pub fn write_collection(path: &Path, entries: &[(f64, String)]) -> std::io::Result<()> {
    let parts: Vec<(f64, usize, String)> =
        entries.iter().map(|(t, f)| (*t, 0, f.clone())).collect();
    write_parts(path, &parts)
}

/// Writes a `.pvd` collection of (time, part, relative file name): ParaView opens the
/// parts as one multiblock time series (here fields, particles and the membrane).
pub fn write_parts(path: &Path, entries: &[(f64, usize, String)]) -> std::io::Result<()> {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n",
    );
    for (t, part, file) in entries {
        s.push_str(&format!(
            "    <DataSet timestep=\"{t:e}\" part=\"{part}\" file=\"{file}\"/>\n"
        ));
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    std::fs::write(path, s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reads the file back as a VTK reader would: the header names the arrays and offsets,
    /// the appended block holds (byte count, floats) per array.
    #[test]
    fn round_trips_through_the_appended_block() {
        let g = Grid::new(3, 2, 2, 0.5);
        let dir = std::env::temp_dir().join(format!("foulsim-vtk-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.vti");
        let scalar: Vec<f32> = (0..g.cells()).map(|n| n as f32).collect();
        let vector = to_vtk_order(&g, |i, j, k| [i as f32, j as f32, k as f32], 3);
        write_image_data(
            &path,
            &g,
            &[
                CellArray {
                    name: "s",
                    components: 1,
                    values: scalar.clone(),
                },
                CellArray {
                    name: "v",
                    components: 3,
                    values: vector.clone(),
                },
            ],
        )
        .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        assert!(text.contains("WholeExtent=\"0 3 0 2 0 2\""));
        assert!(
            text.contains("Name=\"v\" NumberOfComponents=\"3\" format=\"appended\" offset=\"56\"")
        );
        let marker = b"encoding=\"raw\">\n   _";
        let start = bytes
            .windows(marker.len())
            .position(|w| w == marker)
            .unwrap()
            + marker.len();
        let n = u64::from_le_bytes(bytes[start..start + 8].try_into().unwrap());
        assert_eq!(n, 48);
        let second = start + 8 + 48;
        let first_vec =
            f32::from_le_bytes(bytes[second + 8 + 12..second + 8 + 16].try_into().unwrap());
        assert_eq!(first_vec, vector[3]); // the second cell's x-index: 1
        assert_eq!(vector[3], 1.0);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
