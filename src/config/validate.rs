//! Checks of a scenario before any work starts. Every error names the key, the value and
//! what was expected.

use super::{InitialParticles, Scenario};

/// What is wrong with a scenario, or with a command-line argument that names one (a
/// validation case). The CLI exits with code 2 on any of these.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ConfigError {
    #[error("scenario key `{key}` = {value}: expected {expected}")]
    Value {
        key: String,
        value: String,
        expected: String,
    },
    #[error("scenario {source_name}: {message}")]
    Syntax {
        /// The file's path, a built-in's name, or "--set" for an override's value.
        source_name: String,
        message: String,
    },
    #[error("cannot read scenario `{path}`: {message}")]
    File { path: String, message: String },
    #[error("--set {set}: {message}")]
    Override { set: String, message: String },
    /// A command-line argument that is not a scenario key (a validation case's name).
    #[error("{what} `{value}`: expected {expected}")]
    Argument {
        what: String,
        value: String,
        expected: String,
    },
}

fn bad(key: &str, value: impl std::fmt::Display, expected: &str) -> ConfigError {
    ConfigError::Value {
        key: key.to_string(),
        value: value.to_string(),
        expected: expected.to_string(),
    }
}

fn positive(key: &str, v: f64, unit: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(key, v, &format!("a positive finite number ({unit})")))
    }
}

fn in_range(key: &str, v: f64, lo: f64, hi: f64, what: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(bad(key, v, what))
    }
}

/// Relative tolerance for "a whole number of cells": lengths come from decimal input.
const WHOLE_CELLS_TOLERANCE: f64 = 1e-6;

/// The largest `particles.concentration`: random sequential addition of equal spheres
/// jams at 0.384 in the bulk (Cooper, Phys. Rev. A 38 (1988) 522), less against walls;
/// the paper's feed is 0.05.
pub const MAX_CONCENTRATION: f64 = 0.35;

/// Room the initial placement keeps from the membrane's feed face, m.
const PLACEMENT_ROOM: f64 = 2e-9;

/// Above this many cells a grid is refused outright (indices and FFT sizes stay far
/// from any integer limit; the paper's grid has 7.5e5).
const MAX_CELLS: f64 = 2.0e9;

/// Resident memory of a run per cell, bytes: 226 MB measured for the paper's 746 496
/// cells without particles (303 B), rounded up for the particles' profiles.
const BYTES_PER_CELL: f64 = 350.0;

impl Scenario {
    /// Refuses, before a run builds its grid, one that needs more memory than this
    /// machine has (the smaller of `/proc/meminfo`'s MemTotal and a cgroup v2 limit,
    /// where they can be read; nothing is refused where neither can). Not part of
    /// [`Scenario::validate`], so that a run made elsewhere can still be reported.
    pub fn check_memory(&self) -> Result<(), ConfigError> {
        let cells = self.cell_count();
        let need = cells * BYTES_PER_CELL;
        let gib = |b: f64| b / f64::from(1u32 << 30);
        match machine_memory() {
            Some(total) if need > total => Err(bad(
                "numerics.cells_per_diameter",
                self.numerics.cells_per_diameter,
                &format!(
                    "a grid that fits this machine's memory ({:.1} GiB): with domain.length \
                     = {:?} m it has {cells:.3e} cells, about {:.1} GiB",
                    gib(total),
                    self.domain.length,
                    gib(need)
                ),
            )),
            _ => Ok(()),
        }
    }

    /// The grid's cell size h = d / cells_per_diameter, m.
    pub fn cell_size(&self) -> f64 {
        self.particles.diameter / f64::from(self.numerics.cells_per_diameter)
    }

    /// The transmembrane pressure at pressure factor 1, Pa: the whole |D| Lx drops across
    /// the membrane and its deposit (DESIGN.md §2), Lx the grid's length (whole cells).
    /// The one value behind the membrane resistance and every stage's Rt.
    pub fn transmembrane_pressure(&self) -> f64 {
        let h = self.cell_size();
        self.drive.pressure_gradient.abs() * (self.domain.length[0] / h).round() * h
    }

    /// Cells of the grid (each length over h, rounded).
    fn cell_count(&self) -> f64 {
        let h = self.cell_size();
        self.domain.length.iter().map(|l| (l / h).round()).product()
    }

    /// The viscous CFL number ν dt/h² of the grid and step (`Setup`'s scales print it; the
    /// advection's stability limit below is √2 times its root).
    pub fn viscous_cfl(&self) -> f64 {
        let h = self.cell_size();
        self.fluid.viscosity / self.fluid.density * self.numerics.dt / (h * h)
    }
}

/// The memory this process may use, bytes: Linux's MemTotal, or a cgroup v2 limit
/// below it; None where neither can be read.
fn machine_memory() -> Option<f64> {
    let total = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|text| {
            let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
            let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
            Some(kib * 1024.0)
        });
    // "max" (no limit) does not parse and leaves MemTotal.
    let limit = std::fs::read_to_string("/sys/fs/cgroup/memory.max")
        .ok()
        .and_then(|t| t.trim().parse::<f64>().ok());
    match (total, limit) {
        (Some(t), Some(l)) => Some(t.min(l)),
        (t, l) => t.or(l),
    }
}

/// An interval that holds at least one time step.
fn at_least_a_step(key: &str, v: f64, dt: f64) -> Result<(), ConfigError> {
    if v >= dt {
        Ok(())
    } else {
        Err(bad(
            key,
            v,
            &format!("at least one time step (numerics.dt = {dt:e} s)"),
        ))
    }
}

impl Scenario {
    /// Validates every key; the first problem found is returned.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.name.trim().is_empty() {
            return Err(bad("name", "\"\"", "a non-empty name"));
        }
        let n = &self.numerics;
        if n.cells_per_diameter < 2 {
            return Err(bad(
                "numerics.cells_per_diameter",
                n.cells_per_diameter,
                "an integer of at least 2",
            ));
        }
        positive("numerics.dt", n.dt, "s")?;
        in_range(
            "numerics.interface_width",
            n.interface_width,
            0.25,
            4.0,
            "a width between 0.25 and 4 cells",
        )?;
        in_range(
            "numerics.particle_substep_safety",
            n.particle_substep_safety,
            1e-4,
            1.0,
            "a fraction in (0, 1]",
        )?;
        in_range(
            "numerics.lubrication_substep_safety",
            n.lubrication_substep_safety,
            1e-4,
            1.5,
            "a fraction in (0, 1.5] (explicit lubrication drag is unstable from 2)",
        )?;
        positive("numerics.lubrication_cutoff", n.lubrication_cutoff, "cells")?;
        if !(n.lubrication_offset.is_finite() && n.lubrication_offset >= 0.0) {
            return Err(bad(
                "numerics.lubrication_offset",
                n.lubrication_offset,
                "a finite number of cells, or 0 for the fit at the interface width",
            ));
        }
        if !(n.tangential_lubrication_offset.is_finite() && n.tangential_lubrication_offset >= 0.0)
        {
            return Err(bad(
                "numerics.tangential_lubrication_offset",
                n.tangential_lubrication_offset,
                "a finite number of cells, or 0 for the fit at the interface width",
            ));
        }
        if n.tangential_lubrication_rotation && !n.tangential_lubrication {
            return Err(bad(
                "numerics.tangential_lubrication_rotation",
                true,
                "false unless numerics.tangential_lubrication = true (it adds rotation to \
                 the tangential part)",
            ));
        }
        if n.tangential_lubrication && n.tangential_offset_cells().is_none() {
            let (xi, _) = crate::particles::lubrication::TANGENTIAL_FITTED_OFFSET;
            return Err(bad(
                "numerics.tangential_lubrication_offset",
                "0 (the fit at the interface width)",
                &format!(
                    "a value in cells at numerics.interface_width = {}: ε_t is fitted only \
                     at {xi} cell (fit one with `foulsim validate wall-slide --set \
                     numerics.interface_width={}`)",
                    n.interface_width, n.interface_width
                ),
            ));
        }
        if n.lubrication_offset == 0.0
            && crate::particles::lubrication::fitted_offset(n.interface_width).is_none()
        {
            let fits = crate::particles::lubrication::FITTED_OFFSETS;
            return Err(bad(
                "numerics.lubrication_offset",
                "0 (the fit at the interface width)",
                &format!(
                    "a value in cells at numerics.interface_width = {}: ε is fitted only \
                     for widths {} … {} cells (fit one with `foulsim validate \
                     wall-approach --set numerics.interface_width={}`)",
                    n.interface_width,
                    fits[0].0,
                    fits[fits.len() - 1].0,
                    n.interface_width
                ),
            ));
        }
        in_range(
            "numerics.lubrication_min_gap",
            n.lubrication_min_gap,
            1e-6,
            0.5,
            "a fraction of the radius in [1e-6, 0.5]",
        )?;

        let f = &self.fluid;
        positive("fluid.density", f.density, "kg/m³")?;
        positive("fluid.viscosity", f.viscosity, "Pa s")?;
        positive("fluid.temperature", f.temperature, "K")?;
        positive("fluid.relative_permittivity", f.relative_permittivity, "-")?;
        positive("fluid.ionic_strength", f.ionic_strength, "mol/L")?;
        if f.valence == 0 {
            return Err(bad("fluid.valence", 0, "a positive integer"));
        }

        let p = &self.particles;
        positive("particles.diameter", p.diameter, "m")?;
        positive("particles.density", p.density, "kg/m³")?;
        positive("particles.youngs_modulus", p.youngs_modulus, "Pa")?;
        in_range(
            "particles.poisson_ratio",
            p.poisson_ratio,
            -0.999,
            0.4999,
            "a Poisson ratio in (-1, 0.5)",
        )?;
        in_range(
            "particles.friction",
            p.friction,
            0.0,
            10.0,
            "a coefficient ≥ 0",
        )?;
        in_range(
            "particles.rolling_friction",
            p.rolling_friction,
            0.0,
            1.0,
            "a coefficient in [0, 1] (the lever arm over the contact's R*)",
        )?;
        in_range(
            "particles.zeta_potential",
            p.zeta_potential,
            -1.0,
            1.0,
            "a potential in V between -1 and 1 (e.g. -40e-3)",
        )?;
        in_range(
            "particles.hamaker",
            p.hamaker,
            0.0,
            1e-17,
            "a Hamaker constant in J, ≥ 0",
        )?;
        in_range(
            "particles.concentration",
            p.concentration,
            0.0,
            MAX_CONCENTRATION,
            &format!(
                "a volume fraction in [0, {MAX_CONCENTRATION}] (the random sequential \
                 addition that places the suspension jams near 0.38)"
            ),
        )?;
        if !(p.restitution > 0.0 && p.restitution <= 1.0) {
            return Err(bad(
                "particles.restitution",
                p.restitution,
                "a restitution coefficient in (0, 1]",
            ));
        }
        positive("particles.min_separation", p.min_separation, "m")?;
        if let InitialParticles::Keyword(k) = &p.initial {
            if k != "random" {
                return Err(bad(
                    "particles.initial",
                    format!("\"{k}\""),
                    "\"random\" or a list of { position = [x, y, z], velocity = [..] }",
                ));
            }
        }

        let h = self.cell_size();
        // Forward-Euler central advection is held stable by the Crank–Nicolson viscosity
        // alone: von Neumann gives |G|² = ((1 − Dk)² + C² k(2 − k)) / (1 + Dk)² with
        // k = 1 − cos θ, D = ν dt/h², so |G| ≤ 1 for every mode while C² ≤ 2D. A bound up
        // to 1 stays allowed as before; above 1, only up to that limit (2.55 at d/9 and
        // 0.4 ns in water, 1.70 at d/6), which a backwash through a cleared pore needs.
        let cfl_limit = (2.0 * self.viscous_cfl()).sqrt();
        let cfl_bound = cfl_limit.max(1.0);
        in_range(
            "numerics.max_cfl",
            n.max_cfl,
            f64::MIN_POSITIVE,
            cfl_bound,
            &format!(
                "an advective CFL bound in (0, {cfl_bound:.3}]: above 1 the explicit \
                 advection is stable only while CFL² ≤ 2 ν dt/h², {:.3}² at this grid and step",
                cfl_limit
            ),
        )?;
        let axes = ["x", "y", "z"];
        for (a, &len) in self.domain.length.iter().enumerate() {
            let key = format!("domain.length[{a}] ({})", axes[a]);
            positive(&key, len, "m")?;
            let cells = len / h;
            if (cells - cells.round()).abs() > WHOLE_CELLS_TOLERANCE * cells.max(1.0)
                || cells.round() < 2.0
            {
                return Err(bad(
                    &key,
                    len,
                    &format!(
                        "a whole number (≥ 2) of cells of h = d/{} = {:.4e} m; it is {:.4} cells",
                        n.cells_per_diameter, h, cells
                    ),
                ));
            }
        }
        let [lx, ly, lz] = self.domain.length;
        let cells = self.cell_count();
        if cells.is_nan() || cells > MAX_CELLS {
            return Err(bad(
                "numerics.cells_per_diameter",
                n.cells_per_diameter,
                &format!(
                    "a grid of at most {MAX_CELLS:.0e} cells: with domain.length = {:?} m it \
                     has {cells:.3e}",
                    self.domain.length
                ),
            ));
        }
        if p.diameter >= ly.min(lz) {
            return Err(bad(
                "particles.diameter",
                p.diameter,
                &format!(
                    "a particle narrower than the periodic section ({:.4e} m), which would \
                     overlap its own image",
                    ly.min(lz)
                ),
            ));
        }
        for (a, &len) in [ly, lz].iter().enumerate() {
            let cells = (len / h).round() as usize;
            if !cells.is_multiple_of(2) {
                return Err(bad(
                    &format!("domain.length[{}] ({})", a + 1, axes[a + 1]),
                    len,
                    "an even number of cells in the periodic directions (FFT symmetry)",
                ));
            }
        }

        let m = &self.membrane;
        positive("membrane.thickness", m.thickness, "m")?;
        positive("membrane.pore_diameter", m.pore_diameter, "m")?;
        let slack = 1e-9 * lx;
        if m.thickness > lx + slack {
            return Err(bad(
                "membrane.thickness",
                m.thickness,
                &format!("a membrane no thicker than the domain's length {lx:.4e} m"),
            ));
        }
        let x0 = m.center_x - 0.5 * m.thickness;
        let x1 = m.center_x + 0.5 * m.thickness;
        if !(m.center_x.is_finite() && x0 >= -slack && x1 <= lx + slack) {
            return Err(bad(
                "membrane.center_x",
                m.center_x,
                &format!(
                    "a membrane inside the domain: center_x ± thickness/2 = [{x0:.4e}, {x1:.4e}] m must lie in [0, {lx:.4e}] m"
                ),
            ));
        }
        if m.pores[0] == 0 || m.pores[1] == 0 {
            return Err(bad(
                "membrane.pores",
                format!("{:?}", m.pores),
                "at least one pore along y and along z, e.g. [2, 2]",
            ));
        }
        let pitch = (ly / f64::from(m.pores[0])).min(lz / f64::from(m.pores[1]));
        if m.pore_diameter >= pitch {
            return Err(bad(
                "membrane.pore_diameter",
                m.pore_diameter,
                &format!(
                    "a pore narrower than its lattice cell ({pitch:.4e} m for pores = {:?} in {ly:.3e} × {lz:.3e} m), so that pores do not overlap",
                    m.pores
                ),
            ));
        }
        positive("membrane.density", m.density, "kg/m³")?;
        positive("membrane.youngs_modulus", m.youngs_modulus, "Pa")?;
        in_range(
            "membrane.poisson_ratio",
            m.poisson_ratio,
            -0.999,
            0.4999,
            "a Poisson ratio in (-1, 0.5)",
        )?;
        in_range(
            "membrane.friction",
            m.friction,
            0.0,
            10.0,
            "a coefficient ≥ 0",
        )?;
        in_range(
            "membrane.rolling_friction",
            m.rolling_friction,
            0.0,
            1.0,
            "a coefficient in [0, 1] (the lever arm over the contact's R*)",
        )?;
        in_range(
            "membrane.zeta_potential",
            m.zeta_potential,
            -1.0,
            1.0,
            "a potential in V between -1 and 1",
        )?;

        if !(self.drive.pressure_gradient.is_finite() && self.drive.pressure_gradient != 0.0) {
            return Err(bad(
                "drive.pressure_gradient",
                self.drive.pressure_gradient,
                "a finite, nonzero pressure gradient in Pa/m (J0 and Rt = ΔP/(μJ) need a \
                 flow; a stage without one is `pressure_factor = 0`)",
            ));
        }
        let a = 0.5 * p.diameter;
        if matches!(p.initial, InitialParticles::Keyword(_)) && p.concentration > 0.0 {
            // The feed region holds the initial suspension and the newborns.
            let need = 2.0 * a + PLACEMENT_ROOM;
            if x0 < need {
                return Err(bad(
                    "particles.diameter",
                    p.diameter,
                    &format!(
                        "a particle that fits in the feed region in front of the membrane \
                         (x < {x0:.4e} m): diameter below {:.4e} m, or a membrane further \
                         from the feed end (membrane.center_x, membrane.thickness)",
                        x0 - PLACEMENT_ROOM
                    ),
                ));
            }
        }

        if self.stage.is_empty() {
            return Err(bad("stage", "[]", "at least one [[stage]]"));
        }
        for (i, s) in self.stage.iter().enumerate() {
            if s.name.trim().is_empty() {
                return Err(bad(&format!("stage[{i}].name"), "\"\"", "a non-empty name"));
            }
            positive(&format!("stage[{i}].duration"), s.duration, "s")?;
            at_least_a_step(&format!("stage[{i}].duration"), s.duration, n.dt)?;
            if !s.pressure_factor.is_finite() {
                return Err(bad(
                    &format!("stage[{i}].pressure_factor"),
                    s.pressure_factor,
                    "a finite factor",
                ));
            }
        }

        let o = &self.output;
        for (key, v) in [
            ("output.every", o.every),
            ("output.snapshot_every", o.snapshot_every),
            ("output.existence_window", o.existence_window),
            ("output.checkpoint_every", o.checkpoint_every),
        ] {
            positive(key, v, "s")?;
            at_least_a_step(key, v, n.dt)?;
        }
        for (i, &t) in o.existence_times.iter().enumerate() {
            let key = format!("output.existence_times[{i}]");
            if !(t.is_finite() && t >= o.existence_window) {
                return Err(bad(
                    &key,
                    t,
                    &format!(
                        "a time in s no earlier than output.existence_window = {:e} s, the \
                         window its profile is the mean of",
                        o.existence_window
                    ),
                ));
            }
            if i > 0 && t <= o.existence_times[i - 1] {
                return Err(bad(
                    &key,
                    t,
                    &format!(
                        "times in increasing order, each after the one before ({:e} s)",
                        o.existence_times[i - 1]
                    ),
                ));
            }
        }

        // Listed particles: inside the box, in the fluid, apart from each other.
        if let InitialParticles::List(list) = &self.particles.initial {
            let m = crate::geometry::MembraneGeometry::from_scenario(self);
            let a = 0.5 * self.particles.diameter;
            let [lx, ly, lz] = self.domain.length;
            for (i, q) in list.iter().enumerate() {
                let key = format!("particles.initial[{i}].position");
                let [x, y, z] = q.position;
                let value = format!("[{x:e}, {y:e}, {z:e}]");
                if !(x >= a && x <= lx - a && (0.0..ly).contains(&y) && (0.0..lz).contains(&z)) {
                    return Err(bad(
                        &key,
                        value,
                        "a centre at least a radius from the x ends, y and z in [0, L)",
                    ));
                }
                if m.signed_distance(q.position) > -a {
                    return Err(bad(
                        &key,
                        value,
                        "a centre at least a radius outside the membrane's solid",
                    ));
                }
                if !q.velocity.iter().all(|v| v.is_finite()) {
                    return Err(bad(
                        &format!("particles.initial[{i}].velocity"),
                        format!("{:?}", q.velocity),
                        "finite m/s",
                    ));
                }
                for (j, o) in list[..i].iter().enumerate() {
                    let s =
                        crate::particles::neighbours::separation(q.position, o.position, [ly, lz]);
                    if crate::vec3::norm(s) < 2.0 * a {
                        return Err(bad(
                            &key,
                            value,
                            &format!("no overlap with particles.initial[{j}]"),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}
