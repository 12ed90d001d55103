//! Log categories and the call into the importer's logger.
//!
//! Error, fatal and discard messages are always passed to the logger (the importer decides
//! what to show); every other category only while debug logging is on for it.

use super::types::{Fmi2CallbackFunctions, Fmi2Status};
use std::ffi::{CStr, CString};

/// The categories, as listed in the descriptions: (name, description).
pub const LOG_CATEGORIES: [(&str, &str); Category::COUNT] = [
    (
        "logEvents",
        "instance life cycle: instantiation, initialization, termination, reset, FMU states",
    ),
    ("logStatusWarning", "calls that return fmi2Warning"),
    ("logStatusDiscard", "steps that return fmi2Discard"),
    ("logStatusError", "calls that return fmi2Error"),
    ("logStatusFatal", "calls that return fmi2Fatal"),
    (
        "logStatusPending",
        "calls that return fmi2Pending (never: steps are synchronous)",
    ),
    ("logAll", "every call"),
    (
        "logStick",
        "stick and release of the rotation and of the axial motion",
    ),
    ("logContact", "lateral contact events of the blades"),
];

/// One log category, by position in [`LOG_CATEGORIES`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    /// `logEvents`.
    Events = 0,
    /// `logStatusWarning`.
    StatusWarning = 1,
    /// `logStatusDiscard`.
    StatusDiscard = 2,
    /// `logStatusError`.
    StatusError = 3,
    /// `logStatusFatal`.
    StatusFatal = 4,
    /// `logStatusPending`.
    StatusPending = 5,
    /// `logAll`.
    All = 6,
    /// `logStick`.
    Stick = 7,
    /// `logContact`.
    Contact = 8,
}

impl Category {
    /// Number of categories (the last one's position plus one).
    pub const COUNT: usize = Category::Contact as usize + 1;

    /// The category a returned status is logged under.
    pub fn for_status(s: Fmi2Status) -> Category {
        match s {
            Fmi2Status::Ok => Category::All,
            Fmi2Status::Warning => Category::StatusWarning,
            Fmi2Status::Discard => Category::StatusDiscard,
            Fmi2Status::Error => Category::StatusError,
            Fmi2Status::Fatal => Category::StatusFatal,
            Fmi2Status::Pending => Category::StatusPending,
        }
    }

    /// Always passed on, whatever the debug-logging settings.
    fn always(self) -> bool {
        matches!(
            self,
            Category::StatusDiscard | Category::StatusError | Category::StatusFatal
        )
    }

    fn c_name(self) -> &'static CStr {
        const NAMES: [&CStr; Category::COUNT] = [
            c"logEvents",
            c"logStatusWarning",
            c"logStatusDiscard",
            c"logStatusError",
            c"logStatusFatal",
            c"logStatusPending",
            c"logAll",
            c"logStick",
            c"logContact",
        ];
        NAMES[self as usize]
    }

    /// Looks a category up by name.
    pub fn from_name(name: &str) -> Option<Category> {
        LOG_CATEGORIES
            .iter()
            .position(|(n, _)| *n == name)
            .map(|i| match i {
                0 => Category::Events,
                1 => Category::StatusWarning,
                2 => Category::StatusDiscard,
                3 => Category::StatusError,
                4 => Category::StatusFatal,
                5 => Category::StatusPending,
                6 => Category::All,
                7 => Category::Stick,
                _ => Category::Contact,
            })
    }
}

/// The importer's logger with the instance name and the category switches.
pub struct Logger {
    callbacks: Fmi2CallbackFunctions,
    name: CString,
    /// Debug logging on (fmi2SetDebugLogging's loggingOn).
    pub debug: bool,
    /// Per-category switches (effective while `debug`).
    pub enabled: [bool; Category::COUNT],
}

impl Logger {
    /// A logger for the instance `name`; `callbacks.logger` must be set.
    pub fn new(callbacks: Fmi2CallbackFunctions, name: CString, debug: bool) -> Logger {
        Logger {
            callbacks,
            name,
            debug,
            enabled: [true; Category::COUNT],
        }
    }

    /// The instance name.
    pub fn name(&self) -> &CStr {
        &self.name
    }

    /// Whether messages of `cat` reach the importer.
    pub fn wants(&self, cat: Category) -> bool {
        cat.always()
            || (self.debug && (self.enabled[cat as usize] || self.enabled[Category::All as usize]))
    }

    /// Passes `message` to the importer under `cat` with `status`, if that category is on.
    pub fn log(&self, status: Fmi2Status, cat: Category, message: &str) {
        if !self.wants(cat) {
            return;
        }
        let Some(logger) = self.callbacks.logger else {
            return;
        };
        let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the importer supplied `logger` at fmi2Instantiate for the life of the
        // instance; every string passed is NUL-terminated and outlives the call, and the
        // format is the fixed "%s" with exactly one string argument.
        unsafe {
            logger(
                self.callbacks.component_environment,
                self.name.as_ptr(),
                status,
                cat.c_name().as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            );
        }
    }
}
