//! From one description per control law to everything the Python side needs of it: the
//! law's gains as `LawSpec` (independent of the compiled joint count), the `AnyLaw` variant,
//! the `#[pyclass]` with its `#[new]` signature and docstring, the construction of the Rust
//! law, and the law's entry in `python/zerog/_native.pyi` (`law_stubs`, which
//! tests/python/test_pybind_stubs.py compares with the committed stubs).
//!
//! A declarative macro rather than a generator like the C ABI's: PyO3 expands its own
//! attributes from the macro's output, and the stubs are plain text, so nothing here has to be
//! written out for another tool to read.
//!
//! A law's description, in `control_laws!` (crate::controllers):
//!
//! ```text
//! /// The class docstring.
//! PyRustName as "PythonName": Variant(RustLaw) {   // Variant: of `LawSpec` and `AnyLaw`
//!     /// One line on the field (its unit, its meaning).
//!     field: kind = default,     // `= default` optional; a Python literal
//!     ...
//! } => expression building `RustLaw` from the fields, a `Result<_, ConfigError>`;
//! ```
//!
//! The kinds of field (`law_field!`): `gain`, a per-joint gain (a number for every joint or a
//! `(dof,)` array); `gain_or_zero`, the same, `None` meaning zero for every joint; `float`, one
//! number; `(choice Type { "text" => Variant, ... })`, one of a few strings. In the building
//! expression a gain is an `SVector<f64, N>`, a `float` an `f64`, a choice its `Type`.

/// The parts of a gains field by its kind: `@spec` the type kept in `LawSpec`, `@param` the
/// Rust type of the constructor's argument, `@parse` the argument checked into its `@spec`
/// value, `@compile` that value for `N` joints, `@stub` its Python type in the stubs.
macro_rules! law_field {
    (@spec gain) => { Vec<f64> };
    (@spec gain_or_zero) => { Vec<f64> };
    (@spec float) => { f64 };
    (@spec (choice $ty:ty { $($text:literal => $variant:ident),+ $(,)? })) => { $ty };

    (@param gain) => { &Bound<'_, PyAny> };
    (@param gain_or_zero) => { Option<&Bound<'_, PyAny>> };
    (@param float) => { f64 };
    (@param (choice $($rest:tt)*)) => { &str };

    (@parse gain, $arg:ident, $dof:ident) => {
        gains($arg, stringify!($arg), $dof)?
    };
    (@parse gain_or_zero, $arg:ident, $dof:ident) => {
        match $arg {
            Some(given) => gains(given, stringify!($arg), $dof)?,
            None => vec![0.0; $dof],
        }
    };
    // The law's constructor checks the number (finite, in range) with its own message.
    (@parse float, $arg:ident, $dof:ident) => { $arg };
    (@parse (choice $ty:ty { $($text:literal => $variant:ident),+ $(,)? }), $arg:ident, $dof:ident) => {
        match $arg {
            $($text => <$ty>::$variant,)+
            other => {
                return Err(PyValueError::new_err(format!(
                    "{}: expected {}, got {other:?}",
                    stringify!($arg),
                    $crate::law_classes::alternatives(&[$($text),+])
                )));
            }
        }
    };

    (@compile gain, $value:ident, $n:ident) => {
        SVector::<f64, $n>::from_column_slice($value)
    };
    (@compile gain_or_zero, $value:ident, $n:ident) => {
        SVector::<f64, $n>::from_column_slice($value)
    };
    (@compile float, $value:ident, $n:ident) => { *$value };
    (@compile (choice $($rest:tt)*), $value:ident, $n:ident) => { *$value };

    (@stub gain) => { String::from("_Gain") };
    (@stub gain_or_zero) => { String::from("Optional[_Gain]") };
    (@stub float) => { String::from("float") };
    (@stub (choice $ty:ty { $($text:literal => $variant:ident),+ $(,)? })) => {
        format!("Literal[{}]", [$(stringify!($text)),+].join(", "))
    };
}
pub(crate) use law_field;

/// Declares, from the list of law descriptions (see the module's documentation): `LawSpec`
/// and its `compile`, `AnyLaw` (through `any_law!`), one `#[pyclass]` per law,
/// `add_law_classes` registering them, and `law_stubs`.
macro_rules! control_laws {
    ($(
        $(#[doc = $doc:literal])*
        $class:ident as $py_name:literal: $variant:ident($law:ident) {
            $(
                #[doc = $field_doc:literal]
                $field:ident: $kind:tt $(= $default:tt)?,
            )+
        } => $build:expr;
    )+) => {
        /// A control law's gains, independent of the compiled joint count.
        #[derive(Clone, Debug)]
        enum LawSpec {
            $($variant { $(#[doc = $field_doc] $field: $crate::law_classes::law_field!(@spec $kind),)+ },)+
        }

        any_law!($($variant($law)),+);

        impl LawSpec {
            fn compile<const N: usize>(&self) -> Result<AnyLaw<N>, zerog_controllers::ConfigError> {
                Ok(match self {
                    $(LawSpec::$variant { $($field),+ } => {
                        $(let $field = $crate::law_classes::law_field!(@compile $kind, $field, N);)+
                        AnyLaw::$variant($build?)
                    })+
                })
            }
        }

        $(
            $(#[doc = $doc])*
            #[doc = ""]
            $(#[doc = concat!("``", stringify!($field), "``:", $field_doc)])+
            #[pyclass(module = "zerog", name = $py_name, extends = PyController)]
            pub struct $class;

            #[pymethods]
            impl $class {
                #[new]
                #[pyo3(signature = (model, reference, $($field $(= $default)?),+, *, mode="ground", torque_limit=None, torque_rate_limit=None, fault_torque="zero", servo_period=1e-3))]
                #[allow(clippy::too_many_arguments)]
                fn new(
                    model: PyRef<'_, PyModel>,
                    reference: PyRef<'_, PyReference>,
                    $($field: $crate::law_classes::law_field!(@param $kind),)+
                    mode: &str,
                    torque_limit: Option<&Bound<'_, PyAny>>,
                    torque_rate_limit: Option<&Bound<'_, PyAny>>,
                    fault_torque: &str,
                    servo_period: f64,
                ) -> PyResult<PyClassInitializer<Self>> {
                    guard(|| {
                        let dof = model.inner.dof();
                        $(let $field = $crate::law_classes::law_field!(@parse $kind, $field, dof);)+
                        let law = LawSpec::$variant { $($field),+ };
                        Common {
                            model: &model,
                            reference: &reference,
                            mode,
                            torque_limit,
                            torque_rate_limit,
                            fault_torque,
                            servo_period,
                        }
                        .subclass(law, Self)
                    })
                }
            }
        )+

        /// Adds every law's class to the module.
        pub(crate) fn add_law_classes(m: &Bound<'_, PyModule>) -> PyResult<()> {
            $(m.add_class::<$class>()?;)+
            Ok(())
        }

        /// The laws' part of `python/zerog/_native.pyi`, as the descriptions give it.
        pub(crate) fn law_stubs() -> String {
            let laws = [$(
                $crate::law_classes::LawStub {
                    name: $py_name,
                    doc: &[$($doc),*],
                    fields: vec![$(
                        $crate::law_classes::FieldStub {
                            name: stringify!($field),
                            python_type: $crate::law_classes::law_field!(@stub $kind),
                            default: None $(.or(Some(stringify!($default))))?,
                            doc: $field_doc,
                        },
                    )+],
                },
            )+];
            laws.iter().map($crate::law_classes::LawStub::text).collect::<Vec<_>>().join("\n")
        }
    };
}
pub(crate) use control_laws;

/// `'a' or 'b'`, `'a', 'b' or 'c'`: the accepted strings of a choice, for its error message.
pub(crate) fn alternatives(texts: &[&str]) -> String {
    let quoted: Vec<String> = texts.iter().map(|t| format!("'{t}'")).collect();
    match quoted.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// A gains field as the stubs show it.
pub(crate) struct FieldStub {
    pub(crate) name: &'static str,
    pub(crate) python_type: String,
    /// The default as a Python literal, if the field has one.
    pub(crate) default: Option<&'static str>,
    /// Its line of documentation, with the leading space of a `///` comment.
    pub(crate) doc: &'static str,
}

/// A law's class as the stubs show it.
pub(crate) struct LawStub {
    pub(crate) name: &'static str,
    /// The class documentation's lines, each with the leading space of a `///` comment.
    pub(crate) doc: &'static [&'static str],
    pub(crate) fields: Vec<FieldStub>,
}

/// The width the stubs' argument lines are wrapped to.
const STUB_WIDTH: usize = 100;

/// What every controller constructor takes after its gains, as the stubs show it (the
/// `signature` in `control_laws!` says the same to PyO3).
const COMMON_ARGUMENTS: [&str; 6] = [
    "*",
    "mode: _Mode = \"ground\"",
    "torque_limit: Optional[_Gain] = None",
    "torque_rate_limit: Optional[_Gain] = None",
    "fault_torque: _FaultTorque = \"zero\"",
    "servo_period: float = 1e-3",
];

impl LawStub {
    /// The docstring as Python holds it: PyO3 drops the leading space of a `///` line, and
    /// the field lines are written without one (`control_laws!`).
    fn docstring(&self) -> String {
        let mut lines: Vec<String> = self
            .doc
            .iter()
            .map(|l| l.strip_prefix(' ').unwrap_or(l).to_string())
            .collect();
        lines.push(String::new());
        lines.extend(
            self.fields
                .iter()
                .map(|f| format!("``{}``:{}", f.name, f.doc)),
        );
        lines.join("\n")
    }

    /// The class's stub.
    pub(crate) fn text(&self) -> String {
        let mut arguments = vec![
            "cls".to_string(),
            "model: Model".into(),
            "reference: Reference".into(),
        ];
        arguments.extend(self.fields.iter().map(|f| match f.default {
            Some(d) => format!("{}: {} = {d}", f.name, f.python_type),
            None => format!("{}: {}", f.name, f.python_type),
        }));
        arguments.extend(COMMON_ARGUMENTS.iter().map(|a| a.to_string()));
        let indent = " ".repeat(8);
        let mut lines = Vec::new();
        let mut line = String::new();
        for argument in arguments {
            let item = format!("{argument},");
            if !line.is_empty() && indent.len() + line.len() + 1 + item.len() > STUB_WIDTH {
                lines.push(format!("{indent}{line}"));
                line.clear();
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(&item);
        }
        lines.push(format!("{indent}{line}"));
        let docstring: Vec<String> = self
            .docstring()
            .lines()
            .map(|l| {
                if l.is_empty() {
                    String::new()
                } else {
                    format!("    {l}")
                }
            })
            .collect();
        format!(
            "@final\nclass {name}(Controller):\n    \"\"\"{docstring}\n    \"\"\"\n\n    def __new__(\n{arguments}\n    ) -> \"{name}\": ...\n",
            name = self.name,
            docstring = docstring.join("\n").trim_start(),
            arguments = lines.join("\n"),
        )
    }
}
