//! One way for the planner's choosable parts (search engines, heuristics, aliases) to describe
//! themselves, as Fast Downward's plugins do: each kind has its name on the command line and a
//! one-line summary, the list of all kinds comes from the same table, and parsing a name gives
//! an error that lists the names.
//!
//! ```
//! use apf_pddl::heuristics::HeuristicKind;
//! let kind: HeuristicKind = "lmcut".parse().unwrap();
//! assert_eq!(kind.name(), "lmcut");
//! assert!(HeuristicKind::ALL.contains(&kind));
//! assert!("nope".parse::<HeuristicKind>().unwrap_err().contains("lmcut"));
//! ```

/// Defines an enum of named kinds with `ALL`, `name()`, `summary()`, `Display` and `FromStr`.
macro_rules! named_kinds {
    (
        $(#[$meta:meta])*
        pub enum $kind:ident ($what:literal) {
            $($(#[$variant_meta:meta])* $variant:ident => $name:literal, $summary:literal;)+
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $kind {
            $($(#[$variant_meta])* $variant,)+
        }

        impl $kind {
            /// Every kind, in the table's order.
            pub const ALL: &'static [$kind] = &[$($kind::$variant),+];

            /// The name on the command line.
            pub fn name(self) -> &'static str {
                match self {
                    $($kind::$variant => $name,)+
                }
            }

            /// What it is, in one line.
            pub fn summary(self) -> &'static str {
                match self {
                    $($kind::$variant => $summary,)+
                }
            }
        }

        impl std::fmt::Display for $kind {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $kind {
            type Err = String;

            fn from_str(text: &str) -> Result<Self, Self::Err> {
                $kind::ALL
                    .iter()
                    .copied()
                    .find(|kind| kind.name() == text)
                    .ok_or_else(|| {
                        let names: Vec<&str> = $kind::ALL.iter().map(|k| k.name()).collect();
                        format!(
                            concat!("unknown ", $what, " `{}`; expected one of {}"),
                            text,
                            names.join(", ")
                        )
                    })
            }
        }
    };
}

pub(crate) use named_kinds;
