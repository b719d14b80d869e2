//! The scenario file: a serde mirror of the TOML (DESIGN.md §4), with the paper's values
//! (Ando et al. 2012, Table 1) as defaults and SI units throughout — the one exception is
//! `fluid.ionic_strength`, given in mol/L as chemists write it (and as the paper does).
//!
//! Flow of a scenario: TOML text → [`overrides::apply`] (`--set table.key=value`) →
//! [`Scenario`] (`deny_unknown_fields`) → [`Scenario::validate`] → [`setup::Setup`] with
//! every derived number computed once.

pub mod builtin;
pub mod overrides;
pub mod setup;
mod validate;

use serde::{Deserialize, Serialize};

pub use validate::ConfigError;

/// A whole scenario. Field names are the scenario keys; they are a contract with users.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// Name of the run; the default output directory is `out/<name>`.
    pub name: String,
    /// Seed of every random stream of the run (thermal noise, feed positions).
    pub seed: u64,
    pub domain: Domain,
    pub numerics: Numerics,
    pub fluid: Fluid,
    pub particles: Particles,
    pub membrane: Membrane,
    pub drive: Drive,
    /// The protocol: stages run in order (`[[stage]]` in TOML).
    pub stage: Vec<Stage>,
    pub output: Output,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            name: "paper-dm3".into(),
            seed: 1,
            domain: Domain::default(),
            numerics: Numerics::default(),
            fluid: Fluid::default(),
            particles: Particles::default(),
            membrane: Membrane::default(),
            drive: Drive::default(),
            stage: vec![Stage::default()],
            output: Output::default(),
        }
    }
}

/// The box. x is the flow direction; y and z are periodic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Domain {
    /// Box size (Lx, Ly, Lz), m. Paper: (16d, 8d, 8d). Each must be a whole number of cells.
    pub length: [f64; 3],
}

impl Default for Domain {
    fn default() -> Self {
        Domain {
            length: [1.6e-6, 0.8e-6, 0.8e-6],
        }
    }
}

/// Everything that sets resolution and accuracy; the physics tables hold none of it, so a
/// convergence study changes only `[numerics]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Numerics {
    /// Cells per particle diameter; the cell size is h = particles.diameter / this. Paper: 9.
    pub cells_per_diameter: u32,
    /// Fluid time step, s. Paper: 0.4 ns.
    pub dt: f64,
    /// Width ξ of the smoothed profile φ = (1 + tanh(s/ξ))/2, in cells. Default 1.
    pub interface_width: f64,
    /// Sub-steps of (Crank–Nicolson viscosity + rigid forcing) per fluid step. 0 = automatic:
    /// the count that puts the scheme's effective no-slip wall on the nominal surface of a
    /// flat wall (see `fluid::wall_offset` and docs/numerics.md). 1 = the paper's plain scheme.
    pub viscous_substeps: u32,
    /// Also project (∇·v = 0 with its own pressure correction) after the forcing of every
    /// viscous sub-step, not only at the end of the step, so that each forcing event acts
    /// on a divergence-free field and a particle meets the pressure reaction of the
    /// momentum it exchanges at that event. Default true (docs/validation.md,
    /// `diffusion`: the kinetic temperature at d/9); no effect with one sub-step.
    pub project_substeps: bool,
    /// Iterations that hold the bodies' interiors at rigid velocity after the corrector:
    /// each zeroes the relative velocity where φ ≥ 0.99 and projects again. Default 0.
    pub solid_iterations: u32,
    /// Predictor pressure: `"paper"` (p* projects the explicit drive, paper Eq. 10) or
    /// `"incremental"` (p* = the previous step's pressure acting on the fluid only).
    pub pressure_scheme: PressureScheme,
    /// Particle sub-step as a fraction of the Hertz contact time at 10 m/s impact (the
    /// fastest expected, backwash included). Default 0.05: 20 sub-steps per contact.
    pub particle_substep_safety: f64,
    /// Particle sub-step as a fraction of the shortest lubrication relaxation time m*/ζ(h_min)
    /// (explicit integration of the lubrication drag is stable below 2). Default 0.5.
    pub lubrication_substep_safety: f64,
    /// Particle time integration: `"verlet"` (velocity Verlet, default) or `"paper"`
    /// (explicit Euler velocities, Crank–Nicolson positions, paper §2.3). docs/physics.md
    /// gives the energy test that decided.
    pub particle_integrator: ParticleIntegrator,
    /// Lubrication cutoff gap h_c, in cells: below it the analytic near-field force is added.
    /// Default 4 cells (`foulsim validate wall-approach`: beyond it the grid alone is within
    /// 4 % of Brenner at d/9).
    pub lubrication_cutoff: f64,
    /// Gap ε the smoothed profiles add to a squeeze flow, in cells: the lubrication force
    /// is 6πμR²(1/h − 1/(h + ε)) less its value at h_c. Default 0 = the fit of
    /// `foulsim validate wall-approach` for the interface width (0.55 at ξ = h, 0.29 at
    /// 0.75h, 0.19 at h/2: [`crate::particles::lubrication::fitted_offset`]); a very large value
    /// gives the paper's 1/h − 1/h_c.
    pub lubrication_offset: f64,
    /// Smallest gap used in the lubrication force, as a fraction of the particle radius
    /// (regularisation). Default 0.01.
    pub lubrication_min_gap: f64,
    /// Also add the tangential near-field lubrication (the logarithmic sliding resistance
    /// the grid misses below a cell; `particles::lubrication`). Default false: the paper
    /// and DESIGN.md take the normal component only; docs/results.md gives what it
    /// changes.
    pub tangential_lubrication: bool,
    /// The gap ε_t the smoothed profiles add to a sliding gap, in cells, for the
    /// tangential lubrication. Default 0 = the fit of `foulsim validate wall-slide`
    /// ([`crate::particles::lubrication::TANGENTIAL_FITTED_OFFSET`], at ξ = h only; set
    /// it at other widths).
    pub tangential_lubrication_offset: f64,
    /// With the tangential part on, take the rotational and coupling logarithms too
    /// (`particles::surface_lubrication`): the force acts on the surfaces' relative
    /// velocity and gives torques, so a sphere rolling along a wall and two spheres
    /// rolling on each other are resisted as the exact solutions are. Default false
    /// (translation only; the runs of docs/results.md with "all the near-contact laws" turn
    /// it on).
    pub tangential_lubrication_rotation: bool,
    /// A run stops as unstable when the advective CFL number max|v| dt / h exceeds this.
    pub max_cfl: f64,
}

impl Numerics {
    /// The lubrication offset ε in cells: as set, or (0) the fit for the interface width.
    /// `Scenario::validate` refuses a 0 where no fit covers the width.
    pub fn lubrication_offset_cells(&self) -> f64 {
        if self.lubrication_offset > 0.0 {
            return self.lubrication_offset;
        }
        crate::particles::lubrication::fitted_offset(self.interface_width)
            .expect("validate() refuses an automatic offset without a fit")
    }

    /// The tangential lubrication's ε_t in cells: as set, or (0) the fit at ξ = h;
    /// None where no fit covers the width (`Scenario::validate` refuses that when the
    /// tangential lubrication is on).
    pub fn tangential_offset_cells(&self) -> Option<f64> {
        if self.tangential_lubrication_offset > 0.0 {
            return Some(self.tangential_lubrication_offset);
        }
        let (xi, eps) = crate::particles::lubrication::TANGENTIAL_FITTED_OFFSET;
        ((self.interface_width - xi).abs() < 1e-9).then_some(eps)
    }

    /// The particle sub-step's safety factors [Hertz time, lubrication time].
    pub fn particle_safety(&self) -> [f64; 2] {
        [
            self.particle_substep_safety,
            self.lubrication_substep_safety,
        ]
    }
}

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            cells_per_diameter: 9,
            dt: 0.4e-9,
            interface_width: 1.0,
            viscous_substeps: 0,
            project_substeps: true,
            solid_iterations: 0,
            pressure_scheme: PressureScheme::Incremental,
            particle_substep_safety: 0.05,
            lubrication_substep_safety: 0.5,
            particle_integrator: ParticleIntegrator::Verlet,
            lubrication_cutoff: 4.0,
            lubrication_offset: 0.0,
            lubrication_min_gap: 0.01,
            tangential_lubrication: false,
            tangential_lubrication_offset: 0.0,
            tangential_lubrication_rotation: false,
            max_cfl: 0.5,
        }
    }
}

/// How the particle dynamics advances positions and velocities over a sub-step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ParticleIntegrator {
    /// Velocity Verlet: half kick, drift, forces, half kick (second order, symplectic).
    Verlet,
    /// The paper's: v by explicit Euler, x by Crank–Nicolson (first order in v).
    Paper,
}

/// How the fluid step obtains its predictor pressure p*.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PressureScheme {
    /// p* from ∇²p* = ρ ∇·f (paper Eq. 10); the corrector's p' carries the rest.
    Paper,
    /// p* = p^n, the previous step's total pressure (incremental pressure correction).
    Incremental,
}

/// The solvent (water, Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Fluid {
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Dynamic viscosity μ, Pa s.
    pub viscosity: f64,
    /// Temperature T, K.
    pub temperature: f64,
    /// Relative permittivity ε_r.
    pub relative_permittivity: f64,
    /// Ionic strength of the electrolyte, mol/L (the one non-SI key; 1e-4 mol/L = 0.1 mol/m³).
    pub ionic_strength: f64,
    /// Valence z of the (symmetric) electrolyte's ions.
    pub valence: u32,
    /// The Landau–Lifshitz random stress (thermal fluctuations of the fluid, hence the
    /// particles' Brownian motion), drawn from the streams of `seed`.
    pub thermal_fluctuations: bool,
}

impl Default for Fluid {
    fn default() -> Self {
        Fluid {
            density: 1.0e3,
            viscosity: 1.0e-3,
            temperature: 293.15,
            relative_permittivity: 80.0,
            ionic_strength: 1.0e-4,
            valence: 1,
            thermal_fluctuations: true,
        }
    }
}

/// How the particles are placed at the start.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum InitialParticles {
    /// `"random"`: at `particles.concentration` in the feed region, without overlap.
    Keyword(String),
    /// An explicit list of particles.
    List(Vec<InitialParticle>),
}

/// A string or a list, read by their own kind: a list's error is the list's (a position
/// of two numbers says so), where an untagged enum only says that no variant matched.
impl<'de> Deserialize<'de> for InitialParticles {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Either;
        impl<'de> serde::de::Visitor<'de> for Either {
            type Value = InitialParticles;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("\"random\" or a list of { position = [x, y, z], velocity = [..] }")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
                Ok(InitialParticles::Keyword(v.to_string()))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                seq: A,
            ) -> Result<Self::Value, A::Error> {
                let list = Vec::deserialize(serde::de::value::SeqAccessDeserializer::new(seq))?;
                Ok(InitialParticles::List(list))
            }
        }
        deserializer.deserialize_any(Either)
    }
}

/// One particle of an explicit initial list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialParticle {
    /// Centre, m.
    pub position: [f64; 3],
    /// Velocity, m/s.
    #[serde(default)]
    pub velocity: [f64; 3],
}

/// The colloid: alumina spheres (Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Particles {
    /// Diameter d, m. Sets the cell size through `numerics.cells_per_diameter`.
    pub diameter: f64,
    /// Density, kg/m³.
    pub density: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus: f64,
    /// Poisson ratio.
    pub poisson_ratio: f64,
    /// Coulomb friction coefficient between particles.
    pub friction: f64,
    /// Rolling friction coefficient μ_r between particles: a torque μ_r R* F_n against
    /// their relative rolling. Default 0 (none, as the paper).
    pub rolling_friction: f64,
    /// Zeta potential, V (used as the surface potential of the double layer).
    pub zeta_potential: f64,
    /// Hamaker constant, J.
    pub hamaker: f64,
    /// Volume concentration of the feed, fraction (0.05 = 5 %).
    pub concentration: f64,
    /// Normal restitution coefficient of a contact (not given in the paper). Default 0.5.
    pub restitution: f64,
    /// DLVO forces are evaluated at max(gap, this), m. Default 0.4 nm (a hydrated-layer
    /// scale, below which continuum DLVO has no meaning).
    pub min_separation: f64,
    /// Initial particles: `"random"` or a list of `{ position, velocity }`.
    pub initial: InitialParticles,
}

impl Default for Particles {
    fn default() -> Self {
        Particles {
            diameter: 100e-9,
            density: 3970.0,
            youngs_modulus: 3.65e9,
            poisson_ratio: 0.254,
            friction: 0.1,
            rolling_friction: 0.0,
            zeta_potential: -40e-3,
            hamaker: 4.7e-20,
            concentration: 0.05,
            restitution: 0.5,
            min_separation: 0.4e-9,
            initial: InitialParticles::Keyword("random".into()),
        }
    }
}

/// The track-etched membrane: a slab with an `ny × nz` lattice of straight cylindrical pores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Membrane {
    /// Slab thickness, m. Paper: 4d.
    pub thickness: f64,
    /// Pore diameter d_m, m. Paper: 2.5d, 3d, 3.6d.
    pub pore_diameter: f64,
    /// Pores along y and z; each pore is centred in its lattice cell (Ly/ny × Lz/nz).
    pub pores: [u32; 2],
    /// x of the slab's mid-plane, m.
    pub center_x: f64,
    /// Density, kg/m³.
    pub density: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus: f64,
    /// Poisson ratio.
    pub poisson_ratio: f64,
    /// Coulomb friction coefficient particle–membrane.
    pub friction: f64,
    /// Rolling friction coefficient μ_r particle–membrane (R* = a). Default 0.
    pub rolling_friction: f64,
    /// Zeta potential, V.
    pub zeta_potential: f64,
}

impl Default for Membrane {
    fn default() -> Self {
        Membrane {
            thickness: 400e-9,
            pore_diameter: 300e-9,
            pores: [2, 2],
            center_x: 800e-9,
            density: 3970.0,
            youngs_modulus: 3.65e9,
            poisson_ratio: 0.254,
            friction: 0.1,
            rolling_friction: 0.0,
            zeta_potential: -40e-3,
        }
    }
}

/// The drive: a uniform pressure gradient D (body force −D on the fluid).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Drive {
    /// D_x, Pa/m. Negative drives the flow towards +x. Paper: −2e11 (|D| Lx = 320 kPa).
    pub pressure_gradient: f64,
}

impl Default for Drive {
    fn default() -> Self {
        Drive {
            pressure_gradient: -2.0e11,
        }
    }
}

/// One stage of the protocol.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Stage {
    pub name: String,
    /// Duration, s.
    pub duration: f64,
    /// Multiplies the drive; −8 is the paper's backwash.
    pub pressure_factor: f64,
    /// Particles are fed at the feed face during this stage.
    pub feed: bool,
}

impl Default for Stage {
    fn default() -> Self {
        Stage {
            name: "filtration".into(),
            duration: 30e-6,
            pressure_factor: 1.0,
            feed: true,
        }
    }
}

/// What is written and when.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Output {
    /// Output directory; empty = `out/<name>`.
    pub dir: String,
    /// Interval of `timeseries.csv` rows, s.
    pub every: f64,
    /// Interval of VTK snapshots, s.
    pub snapshot_every: f64,
    /// Times of the particle-existence profiles, s.
    pub existence_times: Vec<f64>,
    /// Each profile is the mean over the window of this length ending at its time, s.
    pub existence_window: f64,
    /// Interval of checkpoints (simulated time), s: a killed run loses at most this much.
    pub checkpoint_every: f64,
}

impl Default for Output {
    fn default() -> Self {
        Output {
            dir: String::new(),
            every: 0.1e-6,
            snapshot_every: 1e-6,
            existence_times: vec![1e-6, 2e-6, 5e-6, 10e-6, 15e-6],
            existence_window: 0.1e-6,
            checkpoint_every: 1e-6,
        }
    }
}

/// Reads a scenario from TOML text with `--set` overrides applied, and validates it.
pub fn parse_scenario(text: &str, sets: &[String]) -> Result<Scenario, ConfigError> {
    parse_named_scenario("text", text, sets)
}

/// The keys whose value is an array of fixed length, and what it holds.
const FIXED_ARRAYS: [(&str, &str); 4] = [
    ("membrane.pores", "2 whole numbers, [along y, along z]"),
    ("domain.length", "3 lengths in m, [Lx, Ly, Lz]"),
    (
        "particles.initial.position",
        "3 coordinates in m, [x, y, z]",
    ),
    (
        "particles.initial.velocity",
        "3 components in m/s, [vx, vy, vz]",
    ),
];

/// A deserializer's "invalid length" names what the key takes (serde's own message for
/// too long an array says only "expected fewer elements").
fn with_array_length(message: String) -> String {
    if !message.contains("invalid length") {
        return message;
    }
    match FIXED_ARRAYS
        .iter()
        .find(|(key, _)| message.contains(&format!("`{key}`")))
    {
        Some((key, holds)) => format!("{} (`{key}` takes {holds})", message.trim_end()),
        None => message,
    }
}

/// A syntax error of the scenario read from `source_name`.
fn syntax(source_name: &str, message: String) -> ConfigError {
    ConfigError::Syntax {
        source_name: source_name.to_string(),
        message,
    }
}

/// The TOML table of a scenario's text.
fn parse_table(source_name: &str, text: &str) -> Result<toml::Table, ConfigError> {
    text.parse()
        .map_err(|e: toml::de::Error| syntax(source_name, e.to_string()))
}

/// A stored scenario read without [`Scenario::validate`] (`report` of a run whose
/// scenario.toml a later version's checks refuse).
pub fn read_unchecked(source_name: &str, text: &str) -> Result<Scenario, ConfigError> {
    Scenario::deserialize(parse_table(source_name, text)?)
        .map_err(|e| syntax(source_name, e.to_string()))
}

/// [`parse_scenario`] with the source's name (a file's path, a built-in's name) for the
/// errors.
pub fn parse_named_scenario(
    source_name: &str,
    text: &str,
    sets: &[String],
) -> Result<Scenario, ConfigError> {
    let mut table = parse_table(source_name, text)?;
    // The file's own table, kept only when overrides may be the ones to blame.
    let from_file = (!sets.is_empty()).then(|| table.clone());
    for set in sets {
        overrides::apply(&mut table, set)?;
    }
    let scenario: Scenario = Scenario::deserialize(table).map_err(|e| {
        // Name the file unless the file alone reads: then an override's value is wrong.
        let file_reads = from_file.is_some_and(|t| Scenario::deserialize(t).is_ok());
        let culprit = if file_reads { "--set" } else { source_name };
        syntax(culprit, with_array_length(e.to_string()))
    })?;
    scenario.validate()?;
    Ok(scenario)
}

/// Loads a scenario by built-in name or file path, applies `--set` overrides, validates.
pub fn load_scenario(name_or_path: &str, sets: &[String]) -> Result<Scenario, ConfigError> {
    let text = match builtin::get(name_or_path) {
        Some(text) => text.to_string(),
        None => {
            let text = std::fs::read_to_string(name_or_path).map_err(|e| ConfigError::File {
                path: name_or_path.to_string(),
                message: format!(
                    "{e} (not a built-in either; `foulsim scenarios` lists the built-ins)"
                ),
            })?;
            // An empty file is a mistake, not a request for the defaults (the paper's
            // full 3d run, hours long), which `paper-dm3` names.
            if text.parse::<toml::Table>().is_ok_and(|t| t.is_empty()) {
                return Err(ConfigError::File {
                    path: name_or_path.to_string(),
                    message: "it holds no keys: expected a scenario (the defaults alone \
                              are the built-in paper-dm3, hours long)"
                        .to_string(),
                });
            }
            text
        }
    };
    parse_named_scenario(name_or_path, &text, sets)
}

impl Scenario {
    /// The output directory: `output.dir`, or `out/<name>` when empty.
    pub fn output_dir(&self) -> std::path::PathBuf {
        if self.output.dir.is_empty() {
            std::path::Path::new("out").join(&self.name)
        } else {
            self.output.dir.clone().into()
        }
    }

    /// The fully resolved scenario as TOML (written as `scenario.toml` by a run).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scenario always serialises")
    }

    /// Total duration of all stages as the run steps them (`simulation::stepped`), s.
    pub fn total_duration(&self) -> f64 {
        self.stage_start(self.stage.len())
    }

    /// When stage `k` starts: the stages before it as the run steps them, s.
    pub fn stage_start(&self, k: usize) -> f64 {
        let dt = self.numerics.dt;
        // From +0.0: an empty float sum is −0.0, which would print as "-0.0000 µs".
        self.stage[..k]
            .iter()
            .fold(0.0, |t, s| t + crate::simulation::stepped(s.duration, dt))
    }

    /// Whether the run holds particles at all (a feed, or a list to start from).
    pub fn has_particles(&self) -> bool {
        self.particles.concentration > 0.0
            || matches!(&self.particles.initial, InitialParticles::List(l) if !l.is_empty())
    }
}
