//! Messages to the master's logger callback, filtered by the log categories of the
//! model description and by fmi2SetDebugLogging.
//!
//! Rules: errors (category `logStatusError`) are always passed on unless that
//! category was switched off by name; warnings and the call trace (`logAll`) only
//! while debug logging is on. The FMU never writes to stdout.

use super::types::*;
use super::LOG_CATEGORIES;
use std::ffi::{CStr, CString};

/// A log category, in the order of [`LOG_CATEGORIES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Error = 0,
    Warning = 1,
    All = 2,
}

impl Category {
    fn name(self) -> &'static CStr {
        match self {
            Category::Error => c"logStatusError",
            Category::Warning => c"logStatusWarning",
            Category::All => c"logAll",
        }
    }
}

/// The logger of one instance.
#[derive(Debug)]
pub struct Log {
    callback: Option<fmi2CallbackLogger>,
    environment: fmi2ComponentEnvironment,
    instance: CString,
    debug: bool,
    enabled: [bool; 3],
}

impl Log {
    pub fn new(callbacks: &fmi2CallbackFunctions, instance: &str, debug: bool) -> Log {
        Log {
            callback: callbacks.logger,
            environment: callbacks.component_environment,
            instance: c_string(instance),
            debug,
            enabled: [true; 3],
        }
    }

    /// fmi2SetDebugLogging: `categories` empty means all of them.
    pub fn configure(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        let mut idx = Vec::with_capacity(categories.len());
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => idx.push(i),
                None => {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return Err(format!(
                        "unknown log category '{c}' (known: {})",
                        known.join(", ")
                    ));
                }
            }
        }
        self.debug = on;
        if idx.is_empty() {
            self.enabled = [true; 3];
        } else {
            for i in idx {
                self.enabled[i] = on;
            }
        }
        Ok(())
    }

    fn wants(&self, category: Category) -> bool {
        let on = self.enabled[category as usize];
        match category {
            Category::Error => on,
            _ => on && self.debug,
        }
    }

    /// Pass `message` to the callback when its category is enabled.
    pub fn emit(&self, status: fmi2Status, category: Category, message: &str) {
        let Some(callback) = self.callback else {
            return;
        };
        if !self.wants(category) {
            return;
        }
        // The message is a printf format for the master: escape '%'.
        let text = c_string(&message.replace('%', "%%"));
        // SAFETY: the callback comes from the master's fmi2CallbackFunctions; all
        // strings are valid NUL-terminated C strings that outlive the call.
        unsafe {
            callback(
                self.environment,
                self.instance.as_ptr(),
                status,
                category.name().as_ptr(),
                text.as_ptr(),
            )
        }
    }

    /// The instance name given to fmi2Instantiate.
    pub fn instance_name(&self) -> String {
        self.instance.to_string_lossy().into_owned()
    }

    pub fn error(&self, message: &str) {
        self.emit(FMI2_ERROR, Category::Error, message);
    }

    pub fn warning(&self, message: &str) {
        self.emit(FMI2_WARNING, Category::Warning, message);
    }

    pub fn trace(&self, message: &str) {
        self.emit(FMI2_OK, Category::All, message);
    }
}

/// A C string of `s` with any NUL replaced, so that no message is ever lost.
pub fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\\0")).unwrap_or_default()
}
