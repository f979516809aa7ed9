//! Messages to the master's logger callback, filtered by the log categories of the
//! model description and by fmi2SetDebugLogging.
//!
//! Rules: errors (category `logStatusError`) are always passed on unless that
//! category was switched off by name. Warnings (`logStatusWarning`) are passed on
//! whenever logging is on (loggingOn at fmi2Instantiate, or any fmi2SetDebugLogging
//! with loggingOn = fmi2True) unless switched off by name: a master that asked for
//! logging gets the reason of every fmi2Warning without naming categories. The
//! call trace (`logAll`) is verbose and opt-in: it is on only when named, or when
//! fmi2SetDebugLogging switches on all categories (nCategories = 0). The FMU never
//! writes to stdout.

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

/// The categories on by default: errors and warnings, not the trace.
const DEFAULT: [bool; 3] = [true, true, false];

/// The master's logger callback: FMI 2.0 passes the instance name and takes a
/// printf format; FMI 3.0 takes the message as plain text.
#[derive(Debug, Clone, Copy)]
enum Callback {
    Fmi2(fmi2CallbackLogger),
    Fmi3(super::fmi3_types::fmi3LogMessageCallback),
}

/// The logger of one instance.
#[derive(Debug)]
pub struct Log {
    callback: Option<Callback>,
    environment: fmi2ComponentEnvironment,
    instance: CString,
    /// Logging is on (loggingOn, or switched on by fmi2SetDebugLogging).
    on: bool,
    /// Per category: not switched off (errors, warnings) or switched on (trace).
    enabled: [bool; 3],
}

impl Log {
    pub fn new(callbacks: &fmi2CallbackFunctions, instance: &str, logging_on: bool) -> Log {
        Log {
            callback: callbacks.logger.map(Callback::Fmi2),
            environment: callbacks.component_environment,
            instance: c_string(instance),
            on: logging_on,
            enabled: DEFAULT,
        }
    }

    /// The logger of an FMI 3.0 instance (`logMessage` may be null: no logging).
    pub fn fmi3(
        callback: Option<super::fmi3_types::fmi3LogMessageCallback>,
        environment: super::fmi3_types::fmi3InstanceEnvironment,
        instance: &str,
        logging_on: bool,
    ) -> Log {
        Log {
            callback: callback.map(Callback::Fmi3),
            environment,
            instance: c_string(instance),
            on: logging_on,
            enabled: DEFAULT,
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
        if idx.is_empty() {
            self.on = on;
            self.enabled = if on { [true; 3] } else { DEFAULT };
        } else {
            self.on |= on;
            for i in idx {
                self.enabled[i] = on;
            }
        }
        Ok(())
    }

    fn wants(&self, category: Category) -> bool {
        let enabled = self.enabled[category as usize];
        match category {
            Category::Error | Category::All => enabled,
            Category::Warning => enabled && self.on,
        }
    }

    /// Does a warning reach the master (a callback, logging on, the category not
    /// switched off)? Checks whose only result is a warning are skipped otherwise.
    pub fn wants_warnings(&self) -> bool {
        self.callback.is_some() && self.wants(Category::Warning)
    }

    /// Pass `message` to the callback when its category is enabled.
    pub fn emit(&self, status: fmi2Status, category: Category, message: &str) {
        let Some(callback) = self.callback else {
            return;
        };
        if !self.wants(category) {
            return;
        }
        // SAFETY: the callback comes from the master (fmi2CallbackFunctions or
        // fmi3InstantiateCoSimulation); all strings are valid NUL-terminated C
        // strings that outlive the call.
        match callback {
            Callback::Fmi2(callback) => {
                // The message is a printf format for the master: escape '%'.
                let text = c_string(&message.replace('%', "%%"));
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
            Callback::Fmi3(callback) => {
                let text = c_string(message);
                unsafe {
                    callback(
                        self.environment,
                        status,
                        category.name().as_ptr(),
                        text.as_ptr(),
                    )
                }
            }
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
