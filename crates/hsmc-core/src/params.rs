//! Physical parameters: the paper's Table of vehicle constants and rotor
//! constants of a real airframe of similar mass (the paper gives none).
//!
//! Generic over the float type ([`Real`], `f64` by default): configuration is
//! read in `f64` and [`VehicleParams::cast`] rounds it for an `f32` core.

use crate::real::Real;

/// Rigid-body and drag parameters of the paper (Section "system parameters").
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct VehicleParams<T = f64> {
    /// Mass m (kg).
    pub mass: T,
    /// Gravity g (m/s²).
    pub gravity: T,
    /// Principal inertias [Ixx, Iyy, Izz] (kg·m²).
    pub inertia: [T; 3],
    /// Linear translational drag [Kdx, Kdy, Kdz] (N·s/m).
    pub drag: [T; 3],
    /// Lower bound of the total thrust Fz (N); the paper's only actuator limit.
    pub fz_min: T,
    /// Upper bound of the total thrust Fz (N).
    pub fz_max: T,
    /// The airframe these parameters describe: `paper` (the paper's
    /// vehicle), `crazyflie` or `hummingbird` (RotorPy's, with their rotor
    /// aerodynamics in the rigid-body plant). Naming one in a configuration
    /// sets its nominal `[vehicle]` and `[rotors]` values first.
    #[cfg_attr(
        feature = "serde",
        serde(skip_serializing_if = "AirframeName::is_paper")
    )]
    pub airframe: AirframeName,
}

/// The airframe table, every airframe once: its variant of
/// [`AirframeName`], the name `[vehicle] airframe`, `--airframe` and
/// Python's `airframe=` take, and for a real airframe (not the paper's
/// vehicle, which is built from the configuration) its builder and arm
/// length in [`crate::rigid_body::airframes`] and the airframe whose tuned
/// gains it flies. `airframe_table!(m)` hands the table to the macro `m`:
/// here it makes [`AirframeName`], in `rigid_body/airframes.rs` the one
/// map from a name to its airframe (the builders resolve there).
macro_rules! airframe_table {
    ($then:ident) => {
        $then! {
            /// The paper's 1.96 kg vehicle, rotors in the "+" layout.
            Paper = "paper";
            /// Bitcraze Crazyflie 2.x (30 g), X layout.
            Crazyflie = "crazyflie" => crazyflie, CRAZYFLIE_ARM, Crazyflie;
            /// AscTec Hummingbird (0.5 kg), X layout.
            Hummingbird = "hummingbird" => hummingbird, HUMMINGBIRD_ARM, Hummingbird;
            #[cfg(feature = "example-airframe")]
            /// The Hummingbird with a 150 g payload at its centre (the
            /// table's example entry), flying the Hummingbird's gains.
            HummingbirdPayload = "hummingbird-payload"
                => example::hummingbird_payload, HUMMINGBIRD_ARM, Hummingbird;
        }
    };
}
pub(crate) use airframe_table;

/// Makes [`AirframeName`] from the airframe table.
macro_rules! airframe_names {
    ($($(#[cfg($c:meta)])? $(#[doc = $d:literal])* $v:ident = $name:literal
        $(=> $build:path, $arm:ident, $tuned:ident)?;)*) => {
        /// `[vehicle] airframe`: which airframe the vehicle is.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
        pub enum AirframeName {
            $($(#[cfg($c)])? $(#[doc = $d])* #[cfg_attr(feature = "serde", serde(rename = $name))] $v,)*
        }

        impl AirframeName {
            /// Every airframe, in the table's order.
            pub const ALL: &'static [AirframeName] = &[$($(#[cfg($c)])? Self::$v,)*];

            /// The name `[vehicle] airframe` and `--airframe` take.
            pub const fn name(self) -> &'static str {
                match self {
                    $($(#[cfg($c)])? Self::$v => $name,)*
                }
            }
        }
    };
}

airframe_table!(airframe_names);

impl Default for AirframeName {
    fn default() -> Self {
        Self::Paper
    }
}

impl AirframeName {
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|a| a.name() == s)
    }

    pub fn is_paper(&self) -> bool {
        *self == Self::Paper
    }
}

// Only in f64 (what configuration reads), so `VehicleParams::default()`
// needs no annotation; `VehicleParams::default().cast::<f32>()` for f32.
impl Default for VehicleParams {
    fn default() -> Self {
        VehicleParams {
            mass: 1.96,
            gravity: 9.81,
            inertia: [0.00149, 0.00153, 0.00532],
            drag: [0.00055670, 0.00055670, 0.0006354],
            fz_min: 0.0,
            fz_max: 50.0,
            airframe: AirframeName::Paper,
        }
    }
}

impl VehicleParams {
    /// Inertias the published Simulink model uses inside its attitude law
    /// (a model mismatch, see docs/deviations.md).
    pub const PUBLISHED_CONTROLLER_INERTIA: [f64; 3] = [0.00219, 0.00432, 0.00578];

    /// The same parameters in another float type.
    pub fn cast<T: Real>(&self) -> VehicleParams<T> {
        VehicleParams {
            mass: T::lit(self.mass),
            gravity: T::lit(self.gravity),
            inertia: self.inertia.map(T::lit),
            drag: self.drag.map(T::lit),
            fz_min: T::lit(self.fz_min),
            fz_max: T::lit(self.fz_max),
            airframe: self.airframe,
        }
    }
}

impl<T: Real> VehicleParams<T> {
    /// Hover thrust m g (N).
    pub fn hover_thrust(&self) -> T {
        self.mass * self.gravity
    }

    /// Clamps a thrust command to `[fz_min, fz_max]`.
    pub fn clamp_thrust(&self, fz: T) -> T {
        crate::real::clamp(fz, self.fz_min, self.fz_max)
    }
}

/// Rotor constants of the mixer. The paper gives none; defaults are those of
/// the PX4 X500 airframe model (PX4-gazebo-models `x500`, 2.0 kg):
/// motor constant 8.54858e-6 N/(rad/s)², moment constant 0.016 m, rotors at
/// (±0.174, ±0.174) m, i.e. 0.246 m from the centre, 150..1000 rad/s.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct RotorParams<T = f64> {
    /// Thrust coefficient k_t (N/(rad/s)²).
    pub kt: T,
    /// Drag-torque coefficient k_d (N·m/(rad/s)²).
    pub kd: T,
    /// Arm length l, centre to rotor axis (m).
    pub arm: T,
    /// Clamp rotor speeds to `[w_min, w_max]`; off by default (the paper has
    /// only the Fz limit), in which case implied speeds are logged only.
    pub limits: bool,
    /// Minimum rotor speed (rad/s), used when `limits` is on.
    pub w_min: T,
    /// Maximum rotor speed (rad/s), used when `limits` is on.
    pub w_max: T,
    /// Where the rotors sit: the paper's "+" or RotorPy's X.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "RotorLayout::is_plus"))]
    pub layout: RotorLayout,
    /// What the actuator stage gives up when a rotor saturates (with
    /// `limits` on).
    #[cfg_attr(
        feature = "serde",
        serde(skip_serializing_if = "Desaturation::is_clamp")
    )]
    pub desaturation: Desaturation,
}

/// `[rotors] desaturation`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Desaturation {
    /// Clamp each rotor speed and apply the wrench of the clamped speeds.
    #[default]
    Clamp,
    /// Reduce the yaw torque first, within the range where no rotor
    /// saturates, then clamp: thrust, roll and pitch keep priority, as in
    /// PX4's sequential desaturation (`src/modules/control_allocator/
    /// ControlAllocation/ControlAllocationSequentialDesaturation.cpp`,
    /// whose yaw is mixed last). The real airframes fly this.
    YawFirst,
}

impl Desaturation {
    pub fn is_clamp(&self) -> bool {
        *self == Self::Clamp
    }
}

/// cos 45° as RotorPy writes it (11 digits, `crazyflie_params.py`), so that
/// the X layout's rotor positions equal RotorPy's to the bit.
#[allow(clippy::approx_constant)]
pub const X_DIAG: f64 = 0.70710678118;

/// `[rotors] layout`. Body frame x forward, y left, z up; `kd` is the yaw
/// torque coefficient k_m of `d_i k_m ω_i²`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum RotorLayout {
    /// The paper's mixer (paper-model.md §2): rotor 1 at +x, 2 at −y, 3 at
    /// −x, 4 at +y, at `arm`; spin directions (−1, 1, −1, 1).
    #[default]
    Plus,
    /// RotorPy's X (`rotorpy/vehicles/crazyflie_params.py`): rotor i at
    /// `arm`·(±1/√2, ±1/√2) in the order (+, +), (+, −), (−, −), (−, +);
    /// spin directions (1, −1, 1, −1).
    X,
}

impl RotorLayout {
    pub fn is_plus(&self) -> bool {
        *self == Self::Plus
    }
}

impl Default for RotorParams {
    fn default() -> Self {
        let kt = 8.54858e-6;
        RotorParams {
            kt,
            kd: 0.016 * kt,
            arm: 0.246,
            limits: false,
            w_min: 150.0,
            w_max: 1000.0,
            layout: RotorLayout::Plus,
            desaturation: Desaturation::Clamp,
        }
    }
}

impl RotorParams {
    /// The same parameters in another float type.
    pub fn cast<T: Real>(&self) -> RotorParams<T> {
        RotorParams {
            kt: T::lit(self.kt),
            kd: T::lit(self.kd),
            arm: T::lit(self.arm),
            limits: self.limits,
            w_min: T::lit(self.w_min),
            w_max: T::lit(self.w_max),
            layout: self.layout,
            desaturation: self.desaturation,
        }
    }
}

#[cfg(feature = "simd")]
impl<L: crate::real::Lanes> VehicleParams<L> {
    /// Lane `l` of every parameter is `of(l)`'s (a Monte Carlo batch whose
    /// runs fly perturbed plants).
    pub fn from_lanes(of: impl Fn(usize) -> VehicleParams) -> Self {
        let f = |g: &dyn Fn(&VehicleParams) -> f64| L::from_lanes(|l| g(&of(l)));
        VehicleParams {
            mass: f(&|p| p.mass),
            gravity: f(&|p| p.gravity),
            inertia: [0, 1, 2].map(|i| f(&|p| p.inertia[i])),
            drag: [0, 1, 2].map(|i| f(&|p| p.drag[i])),
            fz_min: f(&|p| p.fz_min),
            fz_max: f(&|p| p.fz_max),
            airframe: of(0).airframe,
        }
    }
}
