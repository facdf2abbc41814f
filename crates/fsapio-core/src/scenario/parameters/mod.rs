//! Every scalar parameter of a scenario, declared once: [`PARAMETERS`] (in `table.rs`)
//! gives each its dotted name (`"filter.margin"`, the scenario file's `[filter] margin`),
//! where it lives in a [`Scenario`](crate::scenario::Scenario), its [`Kind`] (a real number in a [`Range`], a
//! count, a flag or a named choice), its unit and a one-line description. Its default
//! is the owning struct's `Default` ([`Parameter::default_value`]).
//!
//! Everything that names parameters reads the table: the name lists
//! ([`PARAMETER_NAMES`], [`CHOICE_NAMES`]), reading and setting by name
//! ([`Scenario::parameter`](crate::scenario::Scenario::parameter), [`Scenario::set_choice`](crate::scenario::Scenario::set_choice), …, in `by_name.rs`), the range
//! checks of [`Scenario::validate_parameters`](crate::scenario::Scenario::validate_parameters), the scenario files' reader and writer
//! ([`crate::scenario::file`]), the Python binding (its keyword defaults, `with_parameters`,
//! sweeps) and the parameter table of `docs/scenario-format.md`. So an unknown name is
//! an error everywhere, and a new parameter is one line of the table.
//!
//! Named choices (`"apf.field"`, …) are the string-valued parameters: each is an enum
//! with one table of names ([`crate::error::NamedChoice`]). Scenario files hold them as
//! strings (`[apf] field = "paper"`), Python takes them wherever it takes a parameter.

mod by_name;
mod declaration;
mod names;
mod range;
mod slot;
mod table;

pub(crate) use by_name::qualified;
pub use declaration::{choice, count, count_or_none, flag, real, Kind, Parameter};
pub use names::{choice_values, file_sections, find, CHOICE_NAMES, PARAMETER_NAMES};
pub use range::{Bound, Range};
pub use slot::{Slot, Typed, Value};
pub use table::PARAMETERS;
