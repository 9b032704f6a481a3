//! `--set PATH=VALUE`: a scenario's attribute changed for one run without editing its file,
//! so that a sweep can vary a door's width or a group's speed. PATH names elements from the
//! root down, each with its index among its siblings of that name when there are several, then
//! the attribute: `seconds=60`, `avoidance.margin=0.02`, `group[1].speed=1.5`,
//! `group.random.min=-9 -4`, `door.width=1.2`. The changed file is then read as usual, with all
//! its checks.

use std::fmt;

use crate::asset::dom::{Attr, Document, Element};
use crate::error::short;

/// Nesting a path may name: a scenario's elements are at most three deep.
const MAX_STEPS: usize = 8;

/// One attribute's new value.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Override {
    /// The elements from the root's children down, each with the index given, if any.
    elements: Vec<(String, Option<usize>)>,
    attribute: String,
    value: String,
}

impl Override {
    /// `PATH=VALUE`, as `--set` takes it.
    pub fn parse(text: &str) -> Result<Override, String> {
        let usage = "give PATH=VALUE, e.g. group[0].speed=1.5, door.width=1.2 or seconds=60";
        let (path, value) = text
            .split_once('=')
            .ok_or_else(|| format!("'{}' has no '=': {usage}", short(text)))?;
        let mut names: Vec<&str> = path.trim().split('.').collect();
        // The root may be named or not: `scenario.seconds` is `seconds`.
        if names.len() > 1 && names[0] == "scenario" {
            names.remove(0);
        }
        let attribute = names.pop().unwrap_or_default();
        if !is_name(attribute) {
            return Err(format!(
                "'{}' names no attribute after its last '.': {usage}",
                short(path)
            ));
        }
        if names.len() > MAX_STEPS {
            return Err(format!(
                "'{}' is nested deeper than a scenario's elements go",
                short(path)
            ));
        }
        let elements = names
            .iter()
            .map(|step| {
                element_step(step).ok_or_else(|| {
                    format!(
                        "'{}' in '{}' is not an element name or NAME[INDEX]: {usage}",
                        short(step),
                        short(path)
                    )
                })
            })
            .collect::<Result<_, _>>()?;
        Ok(Override {
            elements,
            attribute: attribute.to_string(),
            value: value.to_string(),
        })
    }

    /// Sets the attribute in `doc`, adding it if the element has none (the scenario's checks
    /// then refuse a name the element does not take). Fails, saying what there is, when a
    /// path's element is not there or an index is needed.
    pub fn apply(&self, doc: &mut Document) -> Result<(), String> {
        let mut element: &mut Element = &mut doc.root;
        for (name, index) in &self.elements {
            let matching: Vec<usize> = (0..element.children.len())
                .filter(|&k| element.children[k].name == *name)
                .collect();
            let chosen = match (matching.len(), index) {
                (0, _) => {
                    let mut present: Vec<&str> =
                        element.children.iter().map(|c| c.name.as_str()).collect();
                    present.sort_unstable();
                    present.dedup();
                    return Err(format!(
                        "<{}> has no <{}>; it has {}",
                        short(&element.name),
                        short(name),
                        if present.is_empty() {
                            "no elements".to_string()
                        } else {
                            present
                                .iter()
                                .map(|n| format!("<{n}>"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        }
                    ));
                }
                (1, None) => matching[0],
                (n, None) => {
                    return Err(format!(
                        "<{}> has {n} <{name}>s: say which, {name}[0] to {name}[{}]",
                        short(&element.name),
                        n - 1
                    ))
                }
                (n, Some(i)) if *i >= n => {
                    return Err(format!(
                        "<{}> has {n} <{name}>{}: {name}[0]{}",
                        short(&element.name),
                        if n == 1 { "" } else { "s" },
                        if n == 1 {
                            String::new()
                        } else {
                            format!(" to {name}[{}]", n - 1)
                        }
                    ))
                }
                (_, Some(i)) => matching[*i],
            };
            element = &mut element.children[chosen];
        }
        match element.attrs.iter_mut().find(|a| a.name == self.attribute) {
            Some(a) => a.value.clone_from(&self.value),
            None => element.attrs.push(Attr {
                name: self.attribute.clone(),
                value: self.value.clone(),
                pos: element.pos,
            }),
        }
        Ok(())
    }
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (name, index) in &self.elements {
            match index {
                Some(i) => write!(f, "{name}[{i}].")?,
                None => write!(f, "{name}.")?,
            }
        }
        write!(f, "{}={}", self.attribute, self.value)
    }
}

fn is_name(text: &str) -> bool {
    !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// `name` or `name[index]`.
fn element_step(step: &str) -> Option<(String, Option<usize>)> {
    match step.split_once('[') {
        None => is_name(step).then(|| (step.to_string(), None)),
        Some((name, rest)) => {
            let index = rest.strip_suffix(']')?.parse().ok()?;
            is_name(name).then(|| (name.to_string(), Some(index)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    const SCENARIO: &str = r#"<scenario dt="0.1" seconds="10">
  <group count="5" speed="1" radius="0.25"><random min="0 0" max="1 1"/><waypoints points="5 5"/></group>
  <group count="6" speed="1" radius="0.25"><random min="0 0" max="1 1"/><waypoints points="5 5"/></group>
  <door points="0 -5, 0 5" width="1"/>
</scenario>"#;

    fn applied(text: &str) -> Result<Document, String> {
        let mut doc = Document::parse(SCENARIO, Path::new("s.xml")).unwrap();
        Override::parse(text)?.apply(&mut doc)?;
        Ok(doc)
    }

    #[test]
    fn sets_the_named_attribute_and_prints_as_given() {
        let doc = applied("group[1].speed=1.5").unwrap();
        assert_eq!(doc.root.children[1].attr("speed").unwrap().value, "1.5");
        assert_eq!(doc.root.children[0].attr("speed").unwrap().value, "1");
        let doc = applied("door.width=2").unwrap();
        assert_eq!(doc.root.children[2].attr("width").unwrap().value, "2");
        let doc = applied("scenario.seconds=60").unwrap();
        assert_eq!(doc.root.attr("seconds").unwrap().value, "60");
        let doc = applied("group[0].random.min=-1 -2").unwrap();
        assert_eq!(
            doc.root.children[0].children[0].attr("min").unwrap().value,
            "-1 -2"
        );
        assert_eq!(
            Override::parse("group[0].random.min=-1 -2")
                .unwrap()
                .to_string(),
            "group[0].random.min=-1 -2"
        );
    }

    #[test]
    fn says_what_is_there_when_the_path_is_wrong() {
        let e = applied("group.speed=2").unwrap_err();
        assert!(e.contains("2 <group>s") && e.contains("group[1]"), "{e}");
        let e = applied("group[2].speed=2").unwrap_err();
        assert!(e.contains("group[0] to group[1]"), "{e}");
        let e = applied("gate.width=2").unwrap_err();
        assert!(
            e.contains("no <gate>") && e.contains("<door>, <group>"),
            "{e}"
        );
        for bad in ["speed", "group.=1", "group[x].speed=1", "=1", "group[0]=1"] {
            assert!(applied(bad).is_err(), "{bad} was taken");
        }
    }
}
