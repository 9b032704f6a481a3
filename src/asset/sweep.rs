//! Sweep files (`*.sweep.xml`): one scenario run over a grid of attribute values and seeds,
//! each run a `crowd simulate` with `--set` overrides, so that a study of door widths or speeds
//! is one file that any driver (`crowd sweep`, Ray) can run.
//!
//! ```xml
//! <sweep scenario="bottleneck" seeds="1, 2, 3">
//!   <set path="avoidance.model" value="pedestrian"/>
//!   <vary path="door.width" values="0.8, 1.2, 1.6, 2.5"/>
//!   <chart x="door.width" y="door.crossing_flow_per_metre"/>
//! </sweep>
//! ```
//!
//! `<set>` applies to every run; each `<vary>` multiplies the runs by its values (a value that
//! holds commas goes in a child, `<value of="0 -5, 0 5"/>`); the runs are every combination,
//! the first `<vary>` outermost, then each seed. `<chart>` names a varied path for its x axis
//! and a column of the gathered CSV for its y axis.

use std::path::{Path, PathBuf};

use super::dom::{Document, Element};
use super::scenario::Override;
use crate::error::{short, Result};

/// The most runs a sweep may make.
pub const MAX_RUNS: usize = 10_000;

/// A sweep: what it runs and what it charts.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The scenario as `crowd simulate` takes it: a shipped name, or a file's path (relative
    /// to the sweep file as written, from the working folder here).
    pub scenario: String,
    pub seeds: Vec<u64>,
    /// Agents the scenario is scaled to, if given.
    pub agents: Option<usize>,
    /// The overrides every run takes.
    pub fixed: Vec<Override>,
    /// Each varied path and its values, in the file's order.
    pub varied: Vec<(String, Vec<String>)>,
    /// The chart's x (a varied path) and y (a CSV column).
    pub chart: Option<(String, String)>,
}

/// One run of a sweep.
#[derive(Debug, Clone)]
pub struct Run {
    pub index: usize,
    /// The value of each varied path, in the sweep's order.
    pub values: Vec<String>,
    pub seed: u64,
    /// Every override of the run: the sweep's fixed ones, then the varied.
    pub overrides: Vec<Override>,
}

impl Run {
    /// `door.width=0.8 seed=1`.
    pub fn name(&self, sweep: &Sweep) -> String {
        let mut parts: Vec<String> = sweep
            .varied
            .iter()
            .zip(&self.values)
            .map(|((path, _), v)| format!("{path}={v}"))
            .collect();
        parts.push(format!("seed={}", self.seed));
        parts.join(" ")
    }

    /// The arguments of the `crowd simulate` that makes this run (without `--metrics`).
    pub fn simulate_args(&self, sweep: &Sweep) -> Vec<String> {
        let mut args = vec![sweep.scenario.clone()];
        for o in &self.overrides {
            args.extend(["--set".to_string(), o.to_string()]);
        }
        args.extend(["--seed".to_string(), self.seed.to_string()]);
        if let Some(n) = sweep.agents {
            args.extend(["--agents".to_string(), n.to_string()]);
        }
        args
    }

    /// The file its metrics go to in a sweep's folder: `runs/run-0003.json`.
    pub fn metrics_file(&self, dir: &Path) -> PathBuf {
        dir.join("runs").join(format!("run-{:04}.json", self.index))
    }
}

impl Sweep {
    /// Every run, the first varied path outermost, the seeds innermost.
    pub fn runs(&self) -> Vec<Run> {
        let mut combos: Vec<Vec<String>> = vec![Vec::new()];
        for (_, values) in &self.varied {
            combos = combos
                .into_iter()
                .flat_map(|combo| {
                    values.iter().map(move |v| {
                        let mut next = combo.clone();
                        next.push(v.clone());
                        next
                    })
                })
                .collect();
        }
        let mut runs = Vec::new();
        for values in combos {
            for &seed in &self.seeds {
                let mut overrides = self.fixed.clone();
                overrides.extend(self.varied.iter().zip(&values).map(|((path, _), v)| {
                    Override::parse(&format!("{path}={v}")).expect("checked when read")
                }));
                runs.push(Run {
                    index: runs.len(),
                    values: values.clone(),
                    seed,
                    overrides,
                });
            }
        }
        runs
    }
}

pub fn load(path: &Path) -> Result<Sweep> {
    parse(&super::read_text(path)?, path)
}

pub fn parse(text: &str, path: &Path) -> Result<Sweep> {
    let doc = Document::parse(text, path)?;
    let root = &doc.root;
    if root.name != "sweep" {
        return Err(doc.error(
            root.pos,
            format!("expected a <sweep> file, found <{}>", short(&root.name)),
        ));
    }
    root.check_attrs(&doc, &["scenario", "seeds", "agents"])?;
    let scenario_attr = root.required(&doc, "scenario")?;
    let scenario = if super::SHIPPED_SCENARIOS.contains(&scenario_attr.value.as_str()) {
        scenario_attr.value.clone()
    } else {
        super::files::resolve(path, &scenario_attr.value)
            .map_err(|why| doc.error(scenario_attr.pos, format!("scenario: {why}")))?
            .to_string_lossy()
            .into_owned()
    };
    let seeds = match root.attr("seeds") {
        None => vec![1],
        Some(a) => {
            let seeds: Option<Vec<u64>> =
                a.value.split(',').map(|s| s.trim().parse().ok()).collect();
            match seeds {
                Some(s) if !s.is_empty() => s,
                _ => {
                    return Err(doc.error(
                        a.pos,
                        format!(
                            "seeds {}: give whole numbers separated by commas, e.g. \"1, 2, 3\"",
                            crate::error::quoted(&a.value)
                        ),
                    ))
                }
            }
        }
    };
    let agents = match root.attr("agents") {
        None => None,
        Some(a) => Some(
            a.value
                .trim()
                .parse::<usize>()
                .ok()
                .filter(|n| (1..=super::scenario::MAX_AGENTS).contains(n))
                .ok_or_else(|| {
                    doc.error(
                        a.pos,
                        format!(
                            "agents {}: a whole number from 1 to {}",
                            crate::error::quoted(&a.value),
                            super::scenario::MAX_AGENTS
                        ),
                    )
                })?,
        ),
    };
    let mut fixed = Vec::new();
    let mut varied: Vec<(String, Vec<String>)> = Vec::new();
    let mut chart = None;
    for el in &root.children {
        match el.name.as_str() {
            "set" => {
                el.check_attrs(&doc, &["path", "value"])?;
                let path = el.required(&doc, "path")?;
                let value = el.required(&doc, "value")?;
                fixed.push(
                    Override::parse(&format!("{}={}", path.value, value.value))
                        .map_err(|why| doc.error(path.pos, why))?,
                );
            }
            "vary" => {
                let (p, values) = parse_vary(&doc, el)?;
                if varied.iter().any(|(q, _)| *q == p) {
                    return Err(doc.error(el.pos, format!("{p} is varied twice")));
                }
                varied.push((p, values));
            }
            "chart" => {
                el.check_attrs(&doc, &["x", "y"])?;
                if chart.is_some() {
                    return Err(doc.error(el.pos, "a sweep has one <chart>; this is a second"));
                }
                let x = el.required(&doc, "x")?;
                let y = el.required(&doc, "y")?;
                chart = Some((x.value.clone(), y.value.clone(), x.pos));
            }
            other => {
                return Err(doc.error(
                    el.pos,
                    format!(
                        "unknown element <{}> in <sweep>; expected <set>, <vary> or <chart>",
                        short(other)
                    ),
                ))
            }
        }
    }
    let chart = match chart {
        Some((x, y, pos)) => {
            if !varied.iter().any(|(p, _)| *p == x) {
                return Err(doc.error(
                    pos,
                    format!(
                        "the chart's x {} is not a varied path; it is one of: {}",
                        crate::error::quoted(&x),
                        varied
                            .iter()
                            .map(|(p, _)| p.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
            Some((x, y))
        }
        None => None,
    };
    let runs = varied
        .iter()
        .try_fold(seeds.len(), |n, (_, values)| n.checked_mul(values.len()))
        .filter(|&n| n <= MAX_RUNS);
    if runs.is_none() {
        return Err(doc.error(
            root.pos,
            format!("the sweep makes more than {MAX_RUNS} runs; vary fewer values"),
        ));
    }
    Ok(Sweep {
        scenario,
        seeds,
        agents,
        fixed,
        varied,
        chart,
    })
}

/// `<vary path="p" values="a, b"/>` or `<vary path="p"><value of="a"/>...</vary>`.
fn parse_vary(doc: &Document, el: &Element) -> Result<(String, Vec<String>)> {
    el.check_attrs(doc, &["path", "values"])?;
    let path = el.required(doc, "path")?;
    let mut values: Vec<String> = match el.attr("values") {
        Some(a) => a.value.split(',').map(|v| v.trim().to_string()).collect(),
        None => Vec::new(),
    };
    for child in &el.children {
        if child.name != "value" {
            return Err(doc.error(
                child.pos,
                format!(
                    "unknown element <{}> in <vary>; expected <value of=\"...\"/>",
                    short(&child.name)
                ),
            ));
        }
        child.check_attrs(doc, &["of"])?;
        values.push(child.required(doc, "of")?.value.clone());
    }
    if values.is_empty() || values.iter().any(String::is_empty) {
        return Err(doc.error(
            el.pos,
            "a <vary> gives its values, values=\"a, b, c\" (or <value of=\"...\"/> children), none empty",
        ));
    }
    for v in &values {
        Override::parse(&format!("{}={v}", path.value)).map_err(|why| doc.error(path.pos, why))?;
    }
    Ok((path.value.clone(), values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_every_combination_seeds_innermost() {
        let sweep = parse(
            r#"<sweep scenario="bottleneck" seeds="1, 2">
                 <set path="avoidance.model" value="pedestrian"/>
                 <vary path="door.width" values="0.8, 1.2"/>
                 <vary path="group.speed"><value of="1.3"/><value of="1.5"/></vary>
                 <chart x="door.width" y="door.crossing_flow_per_metre"/>
               </sweep>"#,
            Path::new("s.sweep.xml"),
        )
        .unwrap();
        let runs = sweep.runs();
        assert_eq!(runs.len(), 8);
        assert_eq!(
            runs[0].name(&sweep),
            "door.width=0.8 group.speed=1.3 seed=1"
        );
        assert_eq!(
            runs[1].name(&sweep),
            "door.width=0.8 group.speed=1.3 seed=2"
        );
        assert_eq!(
            runs[7].name(&sweep),
            "door.width=1.2 group.speed=1.5 seed=2"
        );
        assert_eq!(
            runs[2].simulate_args(&sweep),
            [
                "bottleneck",
                "--set",
                "avoidance.model=pedestrian",
                "--set",
                "door.width=0.8",
                "--set",
                "group.speed=1.5",
                "--seed",
                "1"
            ]
        );
    }

    #[test]
    fn refuses_what_it_cannot_run() {
        let bad = |text: &str| {
            parse(text, Path::new("s.sweep.xml"))
                .unwrap_err()
                .to_string()
        };
        assert!(bad(r#"<sweep scenario="x" seeds="1, b"/>"#).contains("seeds"));
        assert!(
            bad(r#"<sweep scenario="x"><vary path="a.b" values=""/></sweep>"#).contains("values")
        );
        assert!(bad(
            r#"<sweep scenario="x"><vary path="a.b" values="1"/><chart x="c" y="d"/></sweep>"#
        )
        .contains("not a varied path"));
        assert!(bad(r#"<sweep scenario="/abs.xml"/>"#).contains("absolute"));
        assert!(bad(
            r#"<sweep scenario="x"><vary path="a" values="1"/><vary path="a" values="2"/></sweep>"#
        )
        .contains("varied twice"));
        let many = format!(
            r#"<sweep scenario="x"><vary path="a.b" values="{0}"/><vary path="a.c" values="{0}"/></sweep>"#,
            vec!["1"; 101].join(",")
        );
        assert!(bad(&many).contains("more than 10000 runs"));
    }
}
