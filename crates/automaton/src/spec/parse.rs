//! The steps of [`parse_spec`](super::parse_spec): the format line, the
//! trims, the explicit maneuvers, the maneuver model and the `to` lists.

use std::collections::{HashMap, HashSet};

use toml::Spanned;

use super::{id_list, RawHead, RawManeuver, RawModel, RawSpec, RawTrim, Source, SpecError, SPEC_FORMAT};
use crate::{Kinematics, Maneuver, ManeuverModel, Trim, TrimId};

/// The steps of [`parse_spec`].
impl Source<'_> {
    fn origin(&self) -> String {
        self.origin.to_string()
    }

    fn line_of(&self, s: std::ops::Range<usize>) -> usize {
        self.line(s.start)
    }

    /// The format line: present and [`SPEC_FORMAT`].
    pub(super) fn check_format(&self) -> Result<(), SpecError> {
        let head: RawHead = toml::from_str(self.text).map_err(|e| self.toml_error(&e))?;
        match &head.format {
            None => Err(SpecError::Format {
                origin: self.origin(),
                line: 1,
                found: "missing".into(),
                expected: SPEC_FORMAT.into(),
            }),
            Some(f) if f.get_ref().as_str() != Some(SPEC_FORMAT) => Err(SpecError::Format {
                origin: self.origin(),
                line: self.line(f.span().start),
                found: f.get_ref().to_string(),
                expected: SPEC_FORMAT.into(),
            }),
            Some(_) => Ok(()),
        }
    }

    fn bad(&self, line: usize, item: &str, field: &str, value: f64, valid: &str) -> SpecError {
        SpecError::BadValue {
            origin: self.origin(),
            line,
            item: item.to_string(),
            field: field.to_string(),
            value,
            valid: valid.to_string(),
        }
    }

    fn finite(&self, x: &Spanned<f64>, item: &str, field: &str) -> Result<f64, SpecError> {
        if x.get_ref().is_finite() {
            Ok(*x.get_ref())
        } else {
            Err(self.bad(self.line_of(x.span()), item, field, *x.get_ref(), "a finite number"))
        }
    }

    fn opt_finite(&self, x: &Option<Spanned<f64>>, item: &str, field: &str, default: f64) -> Result<f64, SpecError> {
        match x {
            Some(x) => self.finite(x, item, field),
            None => Ok(default),
        }
    }

    /// The `[[trim]]` tables: ids unique, numbers finite, coasting costs >= 0.
    pub(super) fn trims(&self, raw: &RawSpec) -> Result<Vec<Trim>, SpecError> {
        if raw.trim.is_empty() {
            return Err(SpecError::Empty { origin: self.origin(), line: self.line_of(raw.kinematics.span()) });
        }
        let mut trims = Vec::with_capacity(raw.trim.len());
        let mut trim_line: HashMap<TrimId, usize> = HashMap::new();
        for t in &raw.trim {
            let id = *t.id.get_ref();
            let line = self.line_of(t.id.span());
            if let Some(&first_line) = trim_line.get(&id) {
                return Err(SpecError::DuplicateTrim { origin: self.origin(), line, id, first_line });
            }
            trim_line.insert(id, line);
            let item = format!("trim {id}");
            let coast = self.opt_finite(&t.coast_cost_rate, &item, "coast_cost_rate", 1.0)?;
            if coast < 0.0 {
                let l = t.coast_cost_rate.as_ref().map_or(line, |c| self.line_of(c.span()));
                return Err(self.bad(l, &item, "coast_cost_rate", coast, "a finite number >= 0"));
            }
            trims.push(Trim {
                id,
                name: t.name.clone(),
                velocity: self.finite(&t.velocity, &item, "velocity")?,
                flight_path_deg: self.opt_finite(&t.flight_path_deg, &item, "flight_path_deg", 0.0)?,
                turn_rate_deg_s: self.opt_finite(&t.turn_rate_deg_s, &item, "turn_rate_deg_s", 0.0)?,
                coast_cost_rate: coast,
            });
        }
        Ok(trims)
    }

    /// One `[[maneuver]]` table, recorded with its line in `seen` (a second
    /// table for the same pair is an error).
    pub(super) fn explicit_maneuver(
        &self,
        m: &RawManeuver,
        trims: &[Trim],
        kinematics: Kinematics,
        seen: &mut HashMap<(TrimId, TrimId), usize>,
    ) -> Result<Maneuver, SpecError> {
        let (from, to) = (*m.from.get_ref(), *m.to.get_ref());
        let line = self.line_of(m.from.span());
        let item = format!("maneuver {from} -> {to}");
        for (id, span) in [(from, m.from.span()), (to, m.to.span())] {
            if !trims.iter().any(|t| t.id == id) {
                return Err(SpecError::UnknownTrim {
                    origin: self.origin(),
                    line: self.line_of(span),
                    item,
                    missing: id,
                    known: id_list(trims.iter().map(|t| t.id)),
                });
            }
        }
        if from == to {
            return Err(SpecError::SelfLoop { origin: self.origin(), line, item });
        }
        if let Some(&first_line) = seen.get(&(from, to)) {
            return Err(SpecError::DuplicateManeuver { origin: self.origin(), line, item, first_line });
        }
        seen.insert((from, to), line);
        let nonneg = |x: &Spanned<f64>, field: &str, valid: &str| {
            let v = *x.get_ref();
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err(self.bad(self.line_of(x.span()), &item, field, v, valid))
            }
        };
        let duration_s = nonneg(&m.duration_s, "duration_s", "a finite number of seconds >= 0")?;
        let cost = match &m.cost {
            Some(c) => nonneg(c, "cost", "a finite number >= 0")?,
            None => duration_s,
        };
        let displacement = self.displacement(m, &item, kinematics)?;
        let heading_change_deg = self.opt_finite(&m.heading_change_deg, &item, "heading_change_deg", 0.0)?;
        Ok(Maneuver { from, to, duration_s, cost, displacement, heading_change_deg, derived: false })
    }

    /// A maneuver's displacement: as many finite components as the kinematics has (zero if absent).
    fn displacement(&self, m: &RawManeuver, item: &str, kinematics: Kinematics) -> Result<Vec<f64>, SpecError> {
        let dim = kinematics.displacement_dim();
        let Some(d) = &m.displacement else { return Ok(vec![0.0; dim]) };
        let dl = self.line_of(d.span());
        if d.get_ref().len() != dim {
            return Err(SpecError::DisplacementLength {
                origin: self.origin(),
                line: dl,
                item: item.to_string(),
                found: d.get_ref().len(),
                expected: dim,
                kinematics,
                labels: displacement_labels(kinematics).into(),
            });
        }
        if let Some(&x) = d.get_ref().iter().find(|x| !x.is_finite()) {
            return Err(self.bad(dl, item, "displacement", x, "finite numbers of feet"));
        }
        Ok(d.get_ref().clone())
    }

    /// The maneuvers of a trim's `to` list, derived by the maneuver model;
    /// pairs with an explicit table get a placeholder its table replaces.
    pub(super) fn derived_group(
        &self,
        t: &RawTrim,
        trim: &Trim,
        trims: &[Trim],
        model: Option<&ManeuverModel>,
        kinematics: Kinematics,
        explicit_line: &HashMap<(TrimId, TrimId), usize>,
    ) -> Result<Vec<Maneuver>, SpecError> {
        let item = format!("trim {}", trim.id);
        let mut group: Vec<Maneuver> = Vec::new();
        let Some(to) = &t.to else { return Ok(group) };
        let line = self.line_of(to.span());
        let targets = parse_to_list(self, to, trim.id, trims, &item)?;
        let asks = !matches!(to.get_ref(), toml::Value::String(s) if s == "none");
        if asks && model.is_none() {
            return Err(SpecError::ToWithoutModel { origin: self.origin(), line, item });
        }
        for target in targets {
            if explicit_line.contains_key(&(trim.id, target)) {
                // Placeholder, replaced by the explicit maneuver.
                group.push(Maneuver {
                    from: trim.id,
                    to: target,
                    duration_s: 0.0,
                    cost: 0.0,
                    displacement: Vec::new(),
                    heading_change_deg: 0.0,
                    derived: false,
                });
                continue;
            }
            let to_trim = trims.iter().find(|x| x.id == target).expect("checked by parse_to_list");
            match model.and_then(|m| m.derive(kinematics, trim, to_trim)) {
                Some(m) => group.push(m),
                None => {
                    return Err(SpecError::Invalid {
                        origin: self.origin(),
                        line,
                        item,
                        what: format!(
                            "the maneuver model cannot derive maneuver {} -> {target} for kinematics \"{kinematics}\"; \
                             list it as a [[maneuver]] table instead",
                            trim.id
                        ),
                    })
                }
            }
        }
        Ok(group)
    }
}

fn displacement_labels(k: Kinematics) -> &'static str {
    match k {
        Kinematics::Line => "[dx] in ft",
        Kinematics::VerticalPlane => "[dx, dz] in ft, forward and up",
        Kinematics::HorizontalPlane => "[forward, left] in ft, body frame of the start heading",
    }
}

pub(super) fn parse_model(
    src: &Source<'_>,
    m: &Spanned<RawModel>,
    kinematics: Kinematics,
) -> Result<ManeuverModel, SpecError> {
    let raw = m.get_ref();
    let line = src.line(m.span().start);
    let item = "[maneuver_model]".to_string();
    let invalid =
        |line: usize, what: String| SpecError::Invalid { origin: src.origin.into(), line, item: item.clone(), what };
    let kind_line = src.line(raw.kind.span().start);
    match raw.kind.get_ref().as_str() {
        "instantaneous" => {
            if let Some(a) = raw.accel_min.as_ref().or(raw.accel_max.as_ref()) {
                return Err(invalid(
                    src.line(a.span().start),
                    "accel_min / accel_max belong to kind = \"constant-acceleration\"; remove them or change the kind"
                        .into(),
                ));
            }
            Ok(ManeuverModel::Instantaneous)
        }
        "constant-acceleration" => {
            if kinematics != Kinematics::Line {
                return Err(invalid(
                    kind_line,
                    format!(
                        "kind = \"constant-acceleration\" needs kinematics = \"line\" (this spec has \"{kinematics}\"); \
                         use kind = \"instantaneous\" or list the maneuvers as [[maneuver]] tables"
                    ),
                ));
            }
            let get = |x: &Option<Spanned<f64>>, field: &str, negative: bool| -> Result<f64, SpecError> {
                let Some(x) = x else {
                    return Err(invalid(line, format!("kind = \"constant-acceleration\" needs `{field}` (ft/s^2)")));
                };
                let v = *x.get_ref();
                let ok = v.is_finite() && if negative { v < 0.0 } else { v > 0.0 };
                if ok {
                    Ok(v)
                } else {
                    Err(SpecError::BadValue {
                        origin: src.origin.into(),
                        line: src.line(x.span().start),
                        item: item.clone(),
                        field: field.into(),
                        value: v,
                        valid: if negative {
                            "a finite deceleration < 0 ft/s^2"
                        } else {
                            "a finite acceleration > 0 ft/s^2"
                        }
                        .into(),
                    })
                }
            };
            Ok(ManeuverModel::ConstantAcceleration {
                accel_min: get(&raw.accel_min, "accel_min", true)?,
                accel_max: get(&raw.accel_max, "accel_max", false)?,
            })
        }
        other => Err(invalid(
            kind_line,
            format!("unknown kind \"{other}\"; valid kinds are \"constant-acceleration\" and \"instantaneous\""),
        )),
    }
}

fn parse_to_list(
    src: &Source<'_>,
    to: &Spanned<toml::Value>,
    from: TrimId,
    trims: &[Trim],
    item: &str,
) -> Result<Vec<TrimId>, SpecError> {
    let line = src.line(to.span().start);
    let invalid = |what: String| SpecError::Invalid { origin: src.origin.into(), line, item: item.into(), what };
    const VALID: &str = "`to` must be \"all\", \"none\" or a list of trim ids such as [2, 3]";
    match to.get_ref() {
        toml::Value::String(s) if s == "all" => Ok(trims.iter().map(|t| t.id).filter(|&id| id != from).collect()),
        toml::Value::String(s) if s == "none" => Ok(Vec::new()),
        toml::Value::Array(list) => {
            let mut out = Vec::with_capacity(list.len());
            let mut seen = HashSet::new();
            for v in list {
                let id = match v {
                    toml::Value::Integer(i) => {
                        TrimId::try_from(*i).map_err(|_| invalid(format!("{i} is not a trim id; {VALID}")))?
                    }
                    other => return Err(invalid(format!("{other} is not a trim id; {VALID}"))),
                };
                if !trims.iter().any(|t| t.id == id) {
                    return Err(SpecError::UnknownTrim {
                        origin: src.origin.into(),
                        line,
                        item: format!("{item}, to"),
                        missing: id,
                        known: id_list(trims.iter().map(|t| t.id)),
                    });
                }
                if id == from {
                    return Err(SpecError::SelfLoop {
                        origin: src.origin.into(),
                        line,
                        item: format!("{item}, to = [... {id} ...]"),
                    });
                }
                if !seen.insert(id) {
                    return Err(SpecError::DuplicateManeuver {
                        origin: src.origin.into(),
                        line,
                        item: format!("{item}, to = [... {id} ...] (maneuver {from} -> {id})"),
                        first_line: line,
                    });
                }
                out.push(id);
            }
            Ok(out)
        }
        other => Err(invalid(format!("{other} is not valid; {VALID}"))),
    }
}
