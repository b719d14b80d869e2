//! Probability of particle existence along x (paper Figs. 6, 9, 10, 14; DESIGN.md §5):
//! at each x, the fraction of the pores' projected cross-section (the union of the pore
//! disks, N π R², seen along x) that particle material covers,
//!
//!   P(x) = Σ_particles Σ_pores A_lens(r(x), R, d) / (N π R²),  r(x)² = a² − (x − X)²,
//!
//! with A_lens the exact area common to the particle's disk at x (radius r, centre (Y, Z))
//! and a pore disk (radius R, axis at distance d), summed over the pore's periodic images
//! (in a one-pore section a particle over the band between two images overlaps both).
//! Particles do not overlap, so the sum is the covered area. P is sampled at cell-centred bins of width h
//! every step of a window of `output.existence_window` ending at each requested time, and
//! averaged over the window.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::geometry::MembraneGeometry;
use crate::particles::neighbours::separation;
use crate::particles::Particle;

/// Area common to two disks of radii r and big_r whose centres are d apart.
pub fn lens_area(r: f64, big_r: f64, d: f64) -> f64 {
    if r <= 0.0 || big_r <= 0.0 || d >= r + big_r {
        return 0.0;
    }
    if d <= (big_r - r).abs() {
        let m = r.min(big_r);
        return PI * m * m;
    }
    let c1 = ((d * d + r * r - big_r * big_r) / (2.0 * d * r)).clamp(-1.0, 1.0);
    let c2 = ((d * d + big_r * big_r - r * r) / (2.0 * d * big_r)).clamp(-1.0, 1.0);
    let k = (-d + r + big_r) * (d + r - big_r) * (d - r + big_r) * (d + r + big_r);
    r * r * c1.acos() + big_r * big_r * c2.acos() - 0.5 * k.max(0.0).sqrt()
}

/// The profile P(x) at bin centres (i + ½) h, i < nx.
pub fn existence_profile(
    particles: &[Particle],
    membrane: &MembraneGeometry,
    h: f64,
    nx: usize,
) -> Vec<f64> {
    let mut p = vec![0.0; nx];
    let big_r = membrane.radius;
    let pores = membrane.pore_count();
    let open = pores as f64 * PI * big_r * big_r;
    if open <= 0.0 {
        return p;
    }
    let [ly, lz] = membrane.section;
    for q in particles {
        let (a, [x, y, z]) = (q.radius, q.position);
        let i0 = (((x - a) / h - 0.5).ceil().max(0.0)) as usize;
        let i1 = ((((x + a) / h - 0.5).floor()) as usize).min(nx.saturating_sub(1));
        for (i, pi) in p.iter_mut().enumerate().take(i1 + 1).skip(i0) {
            let dx = (i as f64 + 0.5) * h - x;
            let r2 = a * a - dx * dx;
            if r2 <= 0.0 {
                continue;
            }
            let r = r2.sqrt();
            for k in 0..pores {
                let [py, pz] = membrane.pore_axis(k);
                let s = separation([0.0, y, z], [0.0, py, pz], membrane.section);
                // The nearest image and its eight neighbours: the lens needs d < r + R
                // ≤ a + R, and every image beyond them is 1.5 periods away or more.
                for jy in -1..=1 {
                    for jz in -1..=1 {
                        let dy = s[1] + f64::from(jy) * ly;
                        let dz = s[2] + f64::from(jz) * lz;
                        *pi += lens_area(r, big_r, dy.hypot(dz)) / open;
                    }
                }
            }
        }
    }
    p
}

/// A profile read at the places the paper's text quotes (§3.2: "the entrance", "the
/// exit", "the inside center of the pore"), each a bin of the profile, or a mean of bins.
/// A sphere resting on a face touches it at a point, so the bin at the face sees the
/// first layer's edges only; that layer's middle plane is one radius out, and its mean
/// over one diameter is the layer's material per volume. All are fractions of the pores'
/// projected cross-section, as P(x) is.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ExistenceReadings {
    /// The profile's time, s.
    pub t: f64,
    /// The bin just outside the feed face (its centre within one bin of the face).
    pub entrance: f64,
    /// The feed side's first particle layer: the bin one radius out from the face, and
    /// the mean of the bins within one diameter of it.
    pub feed_layer_middle: f64,
    pub feed_layer_mean: f64,
    /// The bin at the pores' mid-length.
    pub pore_centre: f64,
    /// The bin just outside the permeate face, and the exit's first layer as the feed's.
    pub exit: f64,
    pub exit_layer_middle: f64,
    pub exit_layer_mean: f64,
}

/// Reads profile `p` (P at bin centres `x`, m, ascending) at the places of
/// [`ExistenceReadings`], for a membrane from `x0` to `x1` and particles of radius `a`.
/// NaN where the profile holds no such bin.
pub fn existence_readings(
    t: f64,
    x: &[f64],
    p: &[f64],
    x0: f64,
    x1: f64,
    a: f64,
) -> ExistenceReadings {
    let nearest = |at: f64| {
        x.iter()
            .zip(p)
            .min_by(|u, v| (u.0 - at).abs().total_cmp(&(v.0 - at).abs()))
            .map_or(f64::NAN, |(_, &v)| v)
    };
    let mean = |lo: f64, hi: f64| {
        let (sum, n) = x
            .iter()
            .zip(p)
            .filter(|(&xi, _)| xi > lo && xi < hi)
            .fold((0.0, 0usize), |(s, n), (_, &v)| (s + v, n + 1));
        if n > 0 {
            sum / n as f64
        } else {
            f64::NAN
        }
    };
    let value = |bin: Option<(&f64, &f64)>| bin.map_or(f64::NAN, |(_, &v)| v);
    ExistenceReadings {
        t,
        entrance: value(x.iter().zip(p).rev().find(|(&xi, _)| xi < x0)),
        feed_layer_middle: nearest(x0 - a),
        feed_layer_mean: mean(x0 - 2.0 * a, x0),
        pore_centre: nearest(0.5 * (x0 + x1)),
        exit: value(x.iter().zip(p).find(|(&xi, _)| xi > x1)),
        exit_layer_middle: nearest(x1 + a),
        exit_layer_mean: mean(x1, x1 + 2.0 * a),
    }
}

/// The time after which a step belongs to the window of length `window` ending at `tk`
/// (steps dt apart): the window takes the steps with t > this and t ≤ tk + dt/2, the
/// window/dt steps of (tk − window, tk].
pub fn window_opens(tk: f64, window: f64, dt: f64) -> f64 {
    tk - window + 0.5 * dt
}

/// Window means of P(x) at the requested times (kept in checkpoints).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExistenceRecorder {
    /// Requested times, s, and the window, s.
    pub times: Vec<f64>,
    pub window: f64,
    /// Per requested time: the sum of the samples and their count.
    pub sums: Vec<Vec<f64>>,
    pub counts: Vec<u64>,
}

impl ExistenceRecorder {
    pub fn new(times: &[f64], window: f64, nx: usize) -> Self {
        ExistenceRecorder {
            times: times.to_vec(),
            window,
            sums: vec![vec![0.0; nx]; times.len()],
            counts: vec![0; times.len()],
        }
    }

    /// Adds a requested time whose window has not begun (`resume --existence-times`),
    /// before the first later one, as the scenario's list has it; `nx` bins.
    pub fn add_time(&mut self, t: f64, nx: usize) {
        let k = self.times.partition_point(|&tk| tk < t);
        self.times.insert(k, t);
        self.sums.insert(k, vec![0.0; nx]);
        self.counts.insert(k, 0);
    }

    /// True when step time t (step dt) falls in the window (t_k − window, t_k].
    fn in_window(&self, tk: f64, t: f64, dt: f64) -> bool {
        t > window_opens(tk, self.window, dt) && t <= tk + 0.5 * dt
    }

    /// True when time t falls in some requested window.
    pub fn wants(&self, t: f64, dt: f64) -> bool {
        self.times.iter().any(|&tk| self.in_window(tk, t, dt))
    }

    /// Adds the profile at time t to every window that holds t.
    pub fn record(&mut self, t: f64, dt: f64, profile: &[f64]) {
        for (k, &tk) in self.times.iter().enumerate() {
            if self.in_window(tk, t, dt) {
                for (s, v) in self.sums[k].iter_mut().zip(profile) {
                    *s += v;
                }
                self.counts[k] += 1;
            }
        }
    }

    /// (time, mean profile) of the windows that ended by time `reached`, s.
    pub fn means(&self, reached: f64) -> Vec<(f64, Vec<f64>)> {
        self.times
            .iter()
            .zip(&self.sums)
            .zip(&self.counts)
            .filter(|((&t, _), &n)| n > 0 && t <= reached)
            .map(|((&t, s), &n)| (t, s.iter().map(|v| v / n as f64).collect()))
            .collect()
    }

    /// Writes `existence.csv`: x (bin centre, m), then one column per requested time that
    /// the run reached by `reached` (s; a window still filling is left out), headed
    /// `t=<seconds>`. Written to a temporary file and renamed over the old one, so a run
    /// killed while writing keeps the previous file whole.
    pub fn write_csv(&self, path: &std::path::Path, h: f64, reached: f64) -> anyhow::Result<()> {
        let means = self.means(reached);
        let tmp = path.with_extension("csv.tmp");
        let mut w = csv::Writer::from_path(&tmp)?;
        let mut header = vec!["x".to_string()];
        header.extend(means.iter().map(|(t, _)| format!("t={t:e}")));
        w.write_record(&header)?;
        let nx = self.sums.first().map_or(0, Vec::len);
        for i in 0..nx {
            let mut rec = vec![format!("{:.6e}", (i as f64 + 0.5) * h)];
            rec.extend(means.iter().map(|(_, p)| format!("{:.6e}", p[i])));
            w.write_record(&rec)?;
        }
        w.flush()?;
        drop(w);
        std::fs::rename(&tmp, path)?;
        Ok(())
    }
}

/// `existence.csv` read back: the bin centres x (m) and, per column, its time (s) and
/// profile.
pub struct ExistenceTable {
    pub x: Vec<f64>,
    pub profiles: Vec<(f64, Vec<f64>)>,
}

impl ExistenceTable {
    pub fn read(path: &std::path::Path) -> anyhow::Result<ExistenceTable> {
        use anyhow::Context;
        let mut rd = csv::Reader::from_path(path)?;
        let times = rd
            .headers()?
            .iter()
            .skip(1)
            .map(|h| {
                h.trim_start_matches("t=")
                    .parse::<f64>()
                    .with_context(|| format!("{}: column {h:?}, expected t=<s>", path.display()))
            })
            .collect::<anyhow::Result<Vec<f64>>>()?;
        let mut table = ExistenceTable {
            x: Vec::new(),
            profiles: times.into_iter().map(|t| (t, Vec::new())).collect(),
        };
        for rec in rd.records() {
            let rec = rec?;
            table.x.push(rec[0].parse()?);
            for (k, (_, p)) in table.profiles.iter_mut().enumerate() {
                p.push(rec[k + 1].parse()?);
            }
        }
        Ok(table)
    }

    /// Each profile read at the places of [`ExistenceReadings`].
    pub fn readings(&self, x0: f64, x1: f64, a: f64) -> Vec<ExistenceReadings> {
        self.profiles
            .iter()
            .map(|(t, p)| existence_readings(*t, &self.x, p, x0, x1, a))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn lens_area_limits_and_half_overlap() {
        assert_eq!(lens_area(1.0, 2.0, 3.5), 0.0);
        assert_relative_eq!(lens_area(1.0, 2.0, 0.5), PI, max_relative = 1e-15);
        // Two unit disks one radius apart: 2π/3 − √3/2 (the classic lens).
        assert_relative_eq!(
            lens_area(1.0, 1.0, 1.0),
            2.0 * PI / 3.0 - 0.75f64.sqrt(),
            max_relative = 1e-12
        );
    }

    #[test]
    fn a_sphere_over_the_band_between_two_images_counts_both() {
        // One 3.6d pore in a 4d section: the band between the pore and its image is 0.4d
        // wide, narrower than the particle. Centred on it, the particle's centre disk
        // overlaps the pore on both sides, 2d from each axis.
        let d = 100e-9;
        let (big_r, l) = (1.8 * d, 4.0 * d);
        let m = MembraneGeometry::new(0.0, 1.0, big_r, [1, 1], [l, l]);
        let a = 0.5 * d;
        let h = 1e-9;
        let q = Particle::new(0, a, 1.0, [500e-9, 0.0, 2.0 * d], [0.0; 3]);
        let p = existence_profile(&[q], &m, h, 1000);
        let both = 2.0 * lens_area(a, big_r, 2.0 * d) / (PI * big_r * big_r);
        assert!(both > 0.0);
        assert_relative_eq!(p[500], both, max_relative = 1e-3);
        // Moved by a period in y and z the particle is the same one: the same profile.
        let q = Particle::new(0, a, 1.0, [500e-9, l, l + 2.0 * d], [0.0; 3]);
        let moved = existence_profile(&[q], &m, h, 1000);
        assert_relative_eq!(moved[500], p[500], max_relative = 1e-12);
    }

    #[test]
    fn a_window_takes_its_length_over_dt_steps() {
        let (dt, window, tk) = (0.4e-9, 0.1e-6, 1e-6);
        let rec = ExistenceRecorder::new(&[tk], window, 1);
        let n = (0..4000)
            .map(|i| f64::from(i) * dt)
            .filter(|&t| rec.in_window(tk, t, dt))
            .count();
        assert_eq!(n, 250);
    }

    #[test]
    fn readings_of_a_sphere_resting_on_each_face_over_the_pore() {
        // One 3d pore (R = 150 nm) in a 400 nm section, the membrane from 600 to 1000 nm,
        // a 50 nm sphere touching each face on the pore's axis; bins of 1 nm.
        let (big_r, a, h) = (150e-9, 50e-9, 1e-9);
        let (x0, x1) = (600e-9, 1000e-9);
        let m = MembraneGeometry::new(x0, x1, big_r, [1, 1], [400e-9, 400e-9]);
        let on = |x| Particle::new(0, a, 1.0, [x, 200e-9, 200e-9], [0.0; 3]);
        let p = existence_profile(&[on(x0 - a), on(x1 + a)], &m, h, 1600);
        let x: Vec<f64> = (0..1600).map(|i| (i as f64 + 0.5) * h).collect();
        let r = existence_readings(2e-6, &x, &p, x0, x1, a);
        let full = (a / big_r).powi(2);
        // The middle plane (0.5 nm off the sphere's centre): π(a² − ¼h²)/πR².
        let middle = (a * a - 0.25 * h * h) / (big_r * big_r);
        assert_relative_eq!(r.feed_layer_middle, middle, max_relative = 1e-9);
        assert_relative_eq!(r.exit_layer_middle, middle, max_relative = 1e-9);
        // Over one diameter a sphere's mean cross-section is two thirds of its largest;
        // the midpoint rule on 100 bins errs by (h/2a)²/2 of it.
        assert_relative_eq!(r.feed_layer_mean, 2.0 / 3.0 * full, max_relative = 1e-3);
        assert_relative_eq!(r.exit_layer_mean, 2.0 / 3.0 * full, max_relative = 1e-3);
        // At the face bin, 0.5 nm from the touching point: π(a² − (a − ½h)²)/πR².
        let edge = (a * a - (a - 0.5 * h).powi(2)) / (big_r * big_r);
        assert_relative_eq!(r.entrance, edge, max_relative = 1e-9);
        assert_relative_eq!(r.exit, edge, max_relative = 1e-9);
        assert!(r.entrance < 0.02 * full);
        assert_eq!(r.pore_centre, 0.0);
        assert_eq!(r.t, 2e-6);
    }

    #[test]
    fn a_sphere_on_a_pore_axis_covers_its_cross_section() {
        let m = MembraneGeometry::new(0.0, 1.0, 150e-9, [2, 2], [800e-9, 800e-9]);
        let a = 50e-9;
        let q = Particle::new(0, a, 1.0, [500e-9, 200e-9, 200e-9], [0.0; 3]);
        let h = 1e-9;
        let p = existence_profile(&[q], &m, h, 1000);
        // The integral over x of the covered area is the sphere's volume.
        let volume: f64 = p.iter().sum::<f64>() * h * 4.0 * PI * 150e-9 * 150e-9;
        assert_relative_eq!(volume, 4.0 / 3.0 * PI * a * a * a, max_relative = 1e-4);
        // At its centre plane: π a² over the four pores' area.
        assert_relative_eq!(
            p[500],
            (a * a) / (4.0 * 150e-9 * 150e-9),
            max_relative = 1e-3
        );
    }
}
