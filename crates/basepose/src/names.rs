//! Enums whose values have names: what the Python bindings and the command line take and show,
//! written once, here in the core.

use crate::error::{Error, Result};

/// An enum whose values have names (`"planar"`, `"left"`, `"yaw"`, `"converged"`, ...).
///
/// ```
/// use basepose::{Base, Named};
///
/// assert_eq!(Base::from_name("fixed")?, Base::Fixed);
/// assert_eq!(Base::Planar.name(), "planar");
/// let err = Base::from_name("holonomic").unwrap_err();
/// assert!(err.to_string().contains("planar, fixed"));
/// # Ok::<(), basepose::Error>(())
/// ```
pub trait Named: Copy + PartialEq + 'static {
    /// What a value is, in an error message (`"base"`, `"free axis"`).
    const WHAT: &'static str;
    /// Every value, in declaration order.
    const VALUES: &'static [Self];

    /// The value's name.
    fn name(self) -> &'static str;

    /// The value named `name`.
    ///
    /// # Errors
    /// [`Error::InvalidName`] listing the valid names.
    fn from_name(name: &str) -> Result<Self> {
        Self::VALUES
            .iter()
            .copied()
            .find(|value| value.name() == name)
            .ok_or_else(|| Error::InvalidName {
                what: Self::WHAT,
                name: name.to_string(),
                valid: Self::VALUES.iter().map(|v| v.name().to_string()).collect(),
            })
    }
}
