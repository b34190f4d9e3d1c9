//! The controller table: each controller listed once, with its command-line
//! name, the paper's label, a short label for crowded figure axes, its plot
//! colour, its gains section and type,
//! and its controller type. [`ControllerKind`], [`ControllerGains`],
//! [`AnyController`] and [`top_surface`] are generated from it; nothing
//! else lists the controllers.

/// Generates the registry types from a table of entries (see the table at
/// the end of this file). Public inside the crate so a test can build a
/// table with an extra controller.
macro_rules! controller_table {
    ($(
        $variant:ident {
            name: $name:literal,
            label: $label:literal,
            short: $short:literal,
            colour: $colour:expr,
            in_paper: $in_paper:literal,
            gains: $field:ident: $gains:ty,
            controller: $($ctrl:ident)::+ $(,)?
        }
    ),+ $(,)?) => {
        /// Every controller, by table entry.
        ///
        /// ```
        /// use hsmc_core::controllers::ControllerKind;
        /// let k = ControllerKind::from_name("chsmc").unwrap();
        /// assert_eq!((k.label(), k.has_top_surface()), ("CHSMC-EKF", true));
        /// assert!(ControllerKind::NAMES.contains(&"pid"));
        /// ```
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum ControllerKind {
            $($variant),+
        }

        impl ControllerKind {
            /// The table's entries, in order.
            pub const ALL: [ControllerKind; [$($name),+].len()] = [$(ControllerKind::$variant),+];
            /// The command-line names, in table order.
            pub const NAMES: [&'static str; [$($name),+].len()] = [$($name),+];

            /// Command-line name (also the gains section and the
            /// `per_controller` key).
            pub const fn name(self) -> &'static str {
                match self {
                    $(ControllerKind::$variant => $name),+
                }
            }

            /// The paper's label (as in the published figures' legends).
            pub const fn label(self) -> &'static str {
                match self {
                    $(ControllerKind::$variant => $label),+
                }
            }

            /// The label without the filter's suffix, for figure axes.
            pub const fn short_label(self) -> &'static str {
                match self {
                    $(ControllerKind::$variant => $short),+
                }
            }

            /// Its section of [`ControllerGains`] (and of the TOML's
            /// `[controllers]`).
            pub const fn gains_section(self) -> &'static str {
                match self {
                    $(ControllerKind::$variant => stringify!($field)),+
                }
            }

            /// The gains of its section that `hsmc tune` searches (its gains
            /// type's [`Tunable`](crate::controllers::Tunable) list).
            pub fn tunable(self) -> &'static [$crate::controllers::TunableGain] {
                use $crate::controllers::Tunable;
                match self {
                    $(ControllerKind::$variant => <$gains>::TUNABLE),+
                }
            }

            /// Whether the paper has it (its five controllers): the
            /// reproduction and the published comparisons fly only these.
            pub const fn in_paper(self) -> bool {
                match self {
                    $(ControllerKind::$variant => $in_paper),+
                }
            }

            /// The paper's controllers, in table order.
            pub fn paper() -> impl Iterator<Item = ControllerKind> {
                Self::ALL.into_iter().filter(|k| k.in_paper())
            }

            /// Line colour in every figure, RGB.
            pub const fn colour(self) -> [u8; 3] {
                match self {
                    $(ControllerKind::$variant => $colour),+
                }
            }

            pub fn from_name(s: &str) -> Option<Self> {
                Self::ALL.into_iter().find(|k| k.name() == s)
            }

            /// Whether it uses the shared position PD
            /// ([`TableEntry::USES_POSITION_PD`](crate::controllers::TableEntry)).
            pub fn uses_position_pd(self) -> bool {
                use $crate::controllers::TableEntry;
                match self {
                    $(ControllerKind::$variant => <$($ctrl)::+<f64>>::USES_POSITION_PD),+
                }
            }

            /// Whether the default lists fly it on the paper's vehicle
            /// ([`TableEntry::ON_PAPER_VEHICLE`](crate::controllers::TableEntry)).
            pub fn on_paper_vehicle(self) -> bool {
                use $crate::controllers::TableEntry;
                match self {
                    $(ControllerKind::$variant => <$($ctrl)::+<f64>>::ON_PAPER_VEHICLE),+
                }
            }

            /// The controllers the default lists fly on a vehicle: every
            /// entry on a real airframe, those with `ON_PAPER_VEHICLE` on
            /// the paper's.
            pub fn defaults(real_airframe: bool) -> impl Iterator<Item = ControllerKind> {
                Self::ALL.into_iter().filter(move |k| real_airframe || k.on_paper_vehicle())
            }

            /// Whether the law has a hierarchical top surface (the HSMCs).
            pub fn has_top_surface(self) -> bool {
                top_surface(self, &ControllerGains::default(), &$crate::State::zeros(),
                    &$crate::reference::RefSample::hold([0.0; 4])).is_some()
            }

            /// Whether this is one of the paper's hierarchical sliding-mode
            /// laws (the controllers with a top surface).
            pub fn is_hsmc(self) -> bool {
                self.has_top_surface()
            }
        }

        /// All controllers' gains, one section per table entry plus the
        /// shared position PD and attitude law; the defaults are the paper's.
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
        #[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
        pub struct ControllerGains {
            pub position_pd: $crate::controllers::attitude::PositionPdGains,
            pub attitude: $crate::controllers::attitude::PdSmcGains,
            $(pub $field: $gains),+
        }

        impl ControllerGains {
            /// The shared sections.
            pub fn shared(&self) -> $crate::controllers::SharedGains<'_> {
                $crate::controllers::SharedGains {
                    position_pd: &self.position_pd,
                    attitude: &self.attitude,
                }
            }

            /// Checks every section; the error names the section.
            pub fn validate(&self) -> Result<(), (&'static str, $crate::controllers::GainError)> {
                use $crate::controllers::Validate;
                self.position_pd.validate().map_err(|e| ("position_pd", e))?;
                self.attitude.validate().map_err(|e| ("attitude", e))?;
                $(self.$field.validate().map_err(|e| ($name, e))?;)+
                Ok(())
            }
        }

        /// Any controller of the table, dispatched without allocation.
        #[derive(Clone, Debug)]
        pub enum AnyController<T: $crate::Real = f64> {
            $($variant($($ctrl)::+<T>)),+
        }

        impl<T: $crate::Real> AnyController<T> {
            /// Builds the controller `kind` with `gains` for a vehicle whose
            /// nominal parameters are `p`, running at period `ts`.
            pub fn new(
                kind: ControllerKind,
                gains: &ControllerGains,
                p: &$crate::params::VehicleParams<T>,
                ts: T,
            ) -> Self {
                use $crate::controllers::TableEntry;
                match kind {
                    $(ControllerKind::$variant => AnyController::$variant(
                        <$($ctrl)::+<T>>::build(&gains.$field, &gains.shared(), p, ts),
                    )),+
                }
            }
        }

        impl<T: $crate::Real> AnyController<T> {
            /// Which table entry this is.
            pub fn kind(&self) -> ControllerKind {
                match self {
                    $(AnyController::$variant(_) => ControllerKind::$variant),+
                }
            }
        }

        impl<T: $crate::Real> $crate::controllers::Controller<T> for AnyController<T> {
            fn reset(&mut self) {
                match self {
                    $(AnyController::$variant(c) => c.reset()),+
                }
            }
            #[inline(always)]
            fn update(
                &mut self,
                x_hat: &$crate::State<T>,
                r: &$crate::reference::RefSample<T>,
            ) -> $crate::controllers::ControlOutput<T> {
                match self {
                    $(AnyController::$variant(c) => c.update(x_hat, r)),+
                }
            }
        }

        /// Top sliding surface of controller `kind` at state `x` (estimate
        /// or true state), `None` for a law without a hierarchy.
        pub fn top_surface(
            kind: ControllerKind,
            g: &ControllerGains,
            x: &$crate::State,
            r: &$crate::reference::RefSample,
        ) -> Option<f64> {
            use $crate::controllers::TableEntry;
            match kind {
                $(ControllerKind::$variant => <$($ctrl)::+<f64>>::top_surface_at(&g.$field, x, r)),+
            }
        }
    };
}

/// The paper's five controllers and the baselines (SE3, the firmware's controllers) as table entries, followed by `$extra`
/// entries: the table below, and a test's table with one more.
macro_rules! paper_controllers {
    ($($extra:tt)*) => {
        controller_table! {
    Ahsmc {
        name: "ahsmc",
        label: "AHSMC-EKF",
        short: "AHSMC",
        colour: [44, 160, 44],
        in_paper: true,
        gains: ahsmc: ahsmc::AhsmcGains,
        controller: ahsmc::Ahsmc,
    },
    Ihsmc {
        name: "ihsmc",
        label: "IHSMC-EKF",
        short: "IHSMC",
        colour: [148, 103, 189],
        in_paper: true,
        gains: ihsmc: ihsmc::IhsmcGains,
        controller: ihsmc::Ihsmc,
    },
    Chsmc {
        name: "chsmc",
        label: "CHSMC-EKF",
        short: "CHSMC",
        colour: [214, 39, 40],
        in_paper: true,
        gains: chsmc: chsmc::ChsmcGains,
        controller: chsmc::Chsmc,
    },
    Pid {
        name: "pid",
        label: "PID-EKF",
        short: "PID",
        colour: [31, 119, 180],
        in_paper: true,
        gains: pid: pid::PidGains,
        controller: pid::Pid,
    },
    Sosmc {
        name: "sosmc",
        label: "SO-SMC-EKF",
        short: "SO-SMC",
        colour: [255, 127, 14],
        in_paper: true,
        gains: sosmc: sosmc::SosmcGains,
        controller: sosmc::Sosmc,
    },
    Se3 {
        name: "se3",
        label: "SE3-EKF",
        short: "SE3",
        colour: [140, 86, 75],
        in_paper: false,
        gains: se3: se3::Se3Gains,
        controller: se3::Se3,
    },
    Mellinger {
        name: "mellinger",
        label: "Mellinger-EKF",
        short: "Mellinger",
        colour: [227, 119, 194],
        in_paper: false,
        gains: mellinger: mellinger::MellingerGains,
        controller: mellinger::Mellinger,
    },
    CfPid {
        name: "cf-pid",
        label: "CF-PID-EKF",
        short: "CF-PID",
        colour: [188, 189, 34],
        in_paper: false,
        gains: cf_pid: cf_pid::CfPidGains,
        controller: cf_pid::CfPid,
    },
    Indi {
        name: "indi",
        label: "INDI-EKF",
        short: "INDI",
        colour: [23, 190, 207],
        in_paper: false,
        gains: indi: indi::IndiGains,
        controller: indi::Indi,
    },
    Px4 {
        name: "px4",
        label: "PX4-EKF",
        short: "PX4",
        colour: [255, 152, 150],
        in_paper: false,
        gains: px4: px4::Px4Gains,
        controller: px4::Px4,
    },
            $($extra)*
        }
    };
}
#[cfg(test)]
pub(crate) use {controller_table, paper_controllers};

use super::{ahsmc, cf_pid, chsmc, ihsmc, indi, mellinger, pid, px4, se3, sosmc};

// The table. Order is the order of every listing (tables, figures, CSVs).
#[cfg(not(feature = "example-controller"))]
paper_controllers! {}

// With the `example-controller` feature: one more controller, to show that
// one file and one entry make a controller of every command and binding.
#[cfg(feature = "example-controller")]
paper_controllers! {
    Example {
        name: "example",
        label: "Example-PD",
        short: "Example",
        colour: [127, 127, 127],
        in_paper: false,
        gains: example: super::example_pd::ExamplePdGains,
        controller: super::example_pd::ExamplePd,
    },
}
