//! The command line's error: any error of the library crates, or a plain message, with its
//! chain of causes. `main` prints it as `error: <message>` and one `caused by: <cause>` line
//! per cause (see [`report`]).

use std::error::Error;
use std::fmt;

/// An error for the user. Boxed, so that `?` takes any library error as it is and its
/// [`Error::source`] chain survives up to `main`; a `String` or `&str` converts too.
pub type CliError = Box<dyn Error + Send + Sync + 'static>;

/// A message in front of the error that caused it: the message is the first line, the cause
/// and its own causes follow.
#[derive(Debug)]
pub struct Context {
    message: String,
    source: CliError,
}

impl fmt::Display for Context {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl Error for Context {
    fn source(&self) -> Option<&(dyn Error + 'static)> {
        Some(&*self.source)
    }
}

/// `source` behind `message`: `message` is the first line printed, `source` and its own
/// causes follow.
pub fn context(message: impl Into<String>, source: impl Into<CliError>) -> CliError {
    Box::new(Context {
        message: message.into(),
        source: source.into(),
    })
}

/// What `main` prints for `e`: `error: <e>`, then `caused by: <cause>` for each error of the
/// source chain. A cause whose text ends the line above is not printed again: some library
/// errors spell out their source at the end of their own message (`"plant step: {0}"`) and
/// also return it. (Only a suffix counts, so that a short cause that merely occurs inside the
/// line above is still shown.)
pub fn report(e: &(dyn Error + 'static)) -> String {
    let mut text = format!("error: {e}");
    let mut shown = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let line = c.to_string();
        if !shown.ends_with(&line) {
            text.push_str("\ncaused by: ");
            text.push_str(&line);
        }
        shown = line;
        cause = c.source();
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug)]
    struct Outer(std::io::Error);

    impl fmt::Display for Outer {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("run.csv: cannot write")
        }
    }

    impl Error for Outer {
        fn source(&self) -> Option<&(dyn Error + 'static)> {
            Some(&self.0)
        }
    }

    #[test]
    fn every_cause_gets_its_own_line() {
        let inner = std::io::Error::new(std::io::ErrorKind::StorageFull, "disk full");
        let e = context("simulate: cannot write the outputs", Outer(inner));
        assert_eq!(
            report(&*e),
            "error: simulate: cannot write the outputs\n\
             caused by: run.csv: cannot write\n\
             caused by: disk full"
        );
    }

    #[test]
    fn a_cause_already_in_the_message_is_not_repeated() {
        #[derive(Debug)]
        struct Spelled(std::io::Error);
        impl fmt::Display for Spelled {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "plan.toml: {}", self.0)
            }
        }
        impl Error for Spelled {
            fn source(&self) -> Option<&(dyn Error + 'static)> {
                Some(&self.0)
            }
        }
        let e = Spelled(std::io::Error::other("no such file"));
        assert_eq!(report(&e), "error: plan.toml: no such file");
        // A short cause that only occurs inside the line (not at its end) is still shown.
        let e = Spelled(std::io::Error::other("plan"));
        let shown = report(&e);
        assert_eq!(
            shown, "error: plan.toml: plan",
            "the cause ends the line: not repeated"
        );
        let e = super::context("plan.toml: cannot read", std::io::Error::other("plan"));
        assert_eq!(
            report(&*e),
            "error: plan.toml: cannot read\ncaused by: plan",
            "a cause inside the line, not at its end, is shown"
        );
    }

    #[test]
    fn a_plain_message_is_one_line() {
        let e: CliError = "give a plan file, or `merge DIR...`".into();
        assert_eq!(report(&*e), "error: give a plan file, or `merge DIR...`");
    }
}
