//! Declaring a table's rows: one line per variable, the same syntax in every FMU's
//! variables crate (`aerobot-variables`, the environment's and the controller's).
//!
//! ```text
//! real!(param  VR, "name", field.path, "unit", "displayUnit" | _, [min?, max?], "description")
//! real!(input  VR, "name", field.path, "unit", _, [min?, max?], "description")
//! real!(output VR, "name", field.path, "unit", _, "description")
//! boolean!(param | output VR, "name", field.path, "description")
//! integer!(param | output VR, "name", field.path, [min?, max?], "description")
//! enumeration!(param VR, "name", field.path, TYPE_NAME, from_i32, "description")
//! enumeration!(output VR, "name", field.path, TYPE_NAME, "description")
//! string!(param VR, "name", field.path, set_checked, "description")
//! ```
//!
//! The `[min, max]` bounds are optional on every kind (either side may be empty). The
//! value struct's type is not named: the accessors' closures take it from the table's
//! declared element type (`Entry<Values>`), so a row can only reach fields of that struct.

/// The [`crate::Entry`] every declaration macro writes: the variable at `field.path` of the
/// table's value struct, with its kinds, unit, range and accessor.
#[doc(hidden)]
#[macro_export]
macro_rules! __entry {
    ($vr:literal, $name:literal, $($f:ident).+, $caus:ident, $var:ident, $unit:expr, $disp:expr,
     $min:expr, $max:expr, $desc:expr, $access:expr) => {
        $crate::Entry {
            name: $name,
            value_reference: $vr,
            causality: $crate::Causality::$caus,
            variability: $crate::Variability::$var,
            initial: None,
            unit: $unit,
            display_unit: $disp,
            min: $min,
            max: $max,
            description: $desc,
            path: stringify!($($f).+),
            access: $access,
        }
    };
}

/// The optional bound of a declaration: `Some` of the expression as f64, `None` if empty.
#[doc(hidden)]
#[macro_export]
macro_rules! __bound {
    () => {
        None
    };
    ($x:expr) => {
        Some($x as f64)
    };
}

/// A Real variable (see the module docs for the forms).
#[macro_export]
macro_rules! real {
    (@disp _) => {
        None
    };
    (@disp $s:literal) => {
        Some($s)
    };
    (@entry $vr:literal, $name:literal, $($f:ident).+, $unit:literal, $disp:tt,
     [$($min:expr)?, $($max:expr)?], $desc:expr, $caus:ident, $var:ident, $set:expr) => {
        $crate::__entry!($vr, $name, $($f).+, $caus, $var, Some($unit), $crate::real!(@disp $disp),
                         $crate::__bound!($($min)?), $crate::__bound!($($max)?), $desc,
                         $crate::Access::Real { get: |v| v.$($f).+, set: $set })
    };
    (param $vr:literal, $name:literal, $($f:ident).+, $unit:literal, $disp:tt,
     [$($min:expr)?, $($max:expr)?], $desc:expr) => {
        $crate::real!(@entry $vr, $name, $($f).+, $unit, $disp, [$($min)?, $($max)?], $desc,
                      Parameter, Fixed, Some(|v, x| v.$($f).+ = x))
    };
    (param $vr:literal, $name:literal, $($f:ident).+, $unit:literal, $disp:tt, $desc:expr) => {
        $crate::real!(param $vr, $name, $($f).+, $unit, $disp, [,], $desc)
    };
    (input $vr:literal, $name:literal, $($f:ident).+, $unit:literal, $disp:tt,
     [$($min:expr)?, $($max:expr)?], $desc:expr) => {
        $crate::real!(@entry $vr, $name, $($f).+, $unit, $disp, [$($min)?, $($max)?], $desc,
                      Input, Continuous, Some(|v, x| v.$($f).+ = x))
    };
    (input $vr:literal, $name:literal, $($f:ident).+, $unit:literal, $disp:tt, $desc:expr) => {
        $crate::real!(input $vr, $name, $($f).+, $unit, $disp, [,], $desc)
    };
    (output $vr:literal, $name:literal, $($f:ident).+, $unit:literal, $disp:tt,
     [$($min:expr)?, $($max:expr)?], $desc:expr) => {
        $crate::real!(@entry $vr, $name, $($f).+, $unit, $disp, [$($min)?, $($max)?], $desc,
                      Output, Continuous, None)
    };
    (output $vr:literal, $name:literal, $($f:ident).+, $unit:literal, $disp:tt, $desc:expr) => {
        $crate::real!(output $vr, $name, $($f).+, $unit, $disp, [,], $desc)
    };
}

/// A Boolean parameter or output (see the module docs).
#[macro_export]
macro_rules! boolean {
    (@entry $vr:literal, $name:literal, $($f:ident).+, $desc:expr, $caus:ident, $var:ident, $set:expr) => {
        $crate::__entry!($vr, $name, $($f).+, $caus, $var, None, None, None, None, $desc,
                         $crate::Access::Boolean { get: |v| v.$($f).+, set: $set })
    };
    (param $vr:literal, $name:literal, $($f:ident).+, $desc:expr) => {
        $crate::boolean!(@entry $vr, $name, $($f).+, $desc, Parameter, Fixed, Some(|v, x| v.$($f).+ = x))
    };
    (output $vr:literal, $name:literal, $($f:ident).+, $desc:expr) => {
        $crate::boolean!(@entry $vr, $name, $($f).+, $desc, Output, Discrete, None)
    };
}

/// An enumeration parameter (`$from` turns the FMI integer into the field's type, or
/// refuses it with a message, see the module docs) or output.
#[macro_export]
macro_rules! enumeration {
    (@entry $vr:literal, $name:literal, $($f:ident).+, $ty:expr, $desc:expr, $caus:ident, $var:ident, $set:expr) => {
        $crate::__entry!($vr, $name, $($f).+, $caus, $var, None, None, None, None, $desc,
                         $crate::Access::Enumeration { type_name: $ty, get: |v| v.$($f).+ as i32, set: $set })
    };
    (param $vr:literal, $name:literal, $($f:ident).+, $ty:expr, $from:path, $desc:expr) => {
        $crate::enumeration!(@entry $vr, $name, $($f).+, $ty, $desc, Parameter, Fixed, Some(|v, x| {
            v.$($f).+ = $from(x)?;
            Ok(())
        }))
    };
    (output $vr:literal, $name:literal, $($f:ident).+, $ty:expr, $desc:expr) => {
        $crate::enumeration!(@entry $vr, $name, $($f).+, $ty, $desc, Output, Discrete, None)
    };
}

/// An Integer parameter (an `i32` field) or output (a field of an integer-like type, read
/// `as i32`), with an optional declared range (see the module docs).
#[macro_export]
macro_rules! integer {
    (@entry $vr:literal, $name:literal, $($f:ident).+, [$($min:expr)?, $($max:expr)?], $desc:expr,
     $caus:ident, $var:ident, $set:expr) => {
        $crate::__entry!($vr, $name, $($f).+, $caus, $var, None, None,
                         $crate::__bound!($($min)?), $crate::__bound!($($max)?), $desc,
                         $crate::Access::Integer { get: |v| v.$($f).+ as i32, set: $set })
    };
    (param $vr:literal, $name:literal, $($f:ident).+, [$($min:expr)?, $($max:expr)?], $desc:expr) => {
        $crate::integer!(@entry $vr, $name, $($f).+, [$($min)?, $($max)?], $desc, Parameter, Fixed,
                         Some(|v, x| v.$($f).+ = x))
    };
    (output $vr:literal, $name:literal, $($f:ident).+, [$($min:expr)?, $($max:expr)?], $desc:expr) => {
        $crate::integer!(@entry $vr, $name, $($f).+, [$($min)?, $($max)?], $desc, Output, Discrete, None)
    };
}

/// A String parameter (a `String` field): `$set` checks a value and stores it, or refuses it
/// with a message naming it (see the module docs).
#[macro_export]
macro_rules! string {
    (param $vr:literal, $name:literal, $($f:ident).+, $set:expr, $desc:expr) => {
        $crate::__entry!($vr, $name, $($f).+, Parameter, Fixed, None, None, None, None, $desc,
                         $crate::Access::String { get: |v| v.$($f).+.as_str(), set: Some($set) })
    };
}

/// A table crate's public functions over its `static TABLE: [Entry<Values>; N]`:
/// `table()`, `entry(name)` and `variables(values)` (the FMI variables with their start
/// values read from `values`).
#[macro_export]
macro_rules! table_functions {
    ($table:ident: $values:ty, $fmu:literal) => {
        #[doc = concat!("Every variable of the ", $fmu, ", in declaration order.")]
        pub fn table() -> &'static [$crate::Entry<$values>] {
            &$table
        }

        /// The table entry of a variable by its FMU name.
        pub fn entry(name: &str) -> Option<&'static $crate::Entry<$values>> {
            $crate::declare::find(&$table, name)
        }

        /// The FMI variables with their start values read from `values`.
        pub fn variables(values: &$values) -> Vec<$crate::Variable> {
            $crate::declare::variables(&$table, values)
        }
    };
}

/// The row of `table` named `name`.
pub fn find<V>(table: &'static [crate::Entry<V>], name: &str) -> Option<&'static crate::Entry<V>> {
    table.iter().find(|e| e.name == name)
}

/// The FMI variables of `table` with their start values read from `values`.
pub fn variables<V>(table: &[crate::Entry<V>], values: &V) -> Vec<crate::Variable> {
    table.iter().map(|e| e.variable(values)).collect()
}
