//! A method configuration: a registered method with its parameters, parsed from the command
//! line's `NAME[:key=value,…]`.

use super::{registry, MethodError, MethodInfo, Params};

/// A registered method and the parameters it is run with.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodConfig {
    pub info: &'static MethodInfo,
    pub params: Params,
}

impl MethodConfig {
    /// Parses `NAME` or `NAME:key=value,key=value` (the form of `--method` and of a sweep
    /// spec's `methods`).
    ///
    /// # Errors
    /// A malformed text, an unknown method or parameter, or a value out of its range.
    ///
    /// # Examples
    /// ```
    /// use axode::method::MethodConfig;
    /// let m = MethodConfig::parse("paper:q_s=0.25,epsilon_mm=8.0").unwrap();
    /// assert_eq!(m.label(), "paper:epsilon_mm=8,q_s=0.25");
    /// assert!(MethodConfig::parse("paper:q_s=-1").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Self, MethodError> {
        let syntax = || MethodError::Syntax {
            text: text.to_string(),
        };
        let (name, rest) = match text.split_once(':') {
            Some((name, rest)) => (name.trim(), Some(rest)),
            None => (text.trim(), None),
        };
        if name.is_empty() {
            return Err(syntax());
        }
        let assignments = match rest {
            None => Vec::new(),
            Some(rest) if rest.trim().is_empty() => Vec::new(),
            Some(rest) => rest
                .split(',')
                .map(|kv| {
                    kv.split_once('=')
                        .filter(|(k, v)| !k.trim().is_empty() && !v.trim().is_empty())
                        .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
                        .ok_or_else(syntax)
                })
                .collect::<Result<Vec<_>, _>>()?,
        };
        let info = registry::find(name)?;
        Ok(Self {
            info,
            params: Params::parse(info.name, info.params, &assignments)?,
        })
    }

    /// The method with its defaults.
    pub fn default_of(info: &'static MethodInfo) -> Self {
        Self {
            info,
            params: Params::default(),
        }
    }

    /// `name`, or `name:params` in canonical form: one text per configuration.
    pub fn label(&self) -> String {
        if self.params.is_empty() {
            self.info.name.to_string()
        } else {
            format!("{}:{}", self.info.name, self.params.text())
        }
    }

    /// What a results document says of it.
    pub fn id(&self) -> MethodId {
        MethodId {
            name: self.info.name.to_string(),
            label: self.label(),
            params: self.params.to_json(),
        }
    }
}

/// Which method, with which parameters, produced a results document.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MethodId {
    pub name: String,
    pub label: String,
    /// The parameters given (the others took the method's defaults).
    pub params: serde_json::Map<String, serde_json::Value>,
}
