//! Why the greedy reconfigured law of Tables 3.7 and 3.10 ends with no
//! solution (issue 8 item 6), shown with the exact oracle instead of the
//! value function.
//!
//! The greedy law is Eq. 2.2 with the nominal value function over the
//! reconfigured automaton. Along its run, the enumeration oracle
//! (`models::longitudinal::ma_oracle`) on the *reconfigured* automaton says
//! from which states the goal can still be reached. The decision that
//! leaves the reachable set is the one that matters: at it, every option is
//! scored again with the *exact nominal* cost-to-go (the oracle on the
//! nominal automaton, not the table), and each option is marked by whether
//! the reconfigured automaton can still reach the goal after it. If the
//! option that loses the goal is the least under the exact nominal scores,
//! Eq. 2.2 with an exact nominal value function takes it too: the dead end
//! is the greedy strategy's, not an error of the table, and no greedy law
//! over this model can do better there.

use std::fmt::Write as _;

use automaton::Automaton;
use dp::HybridProblem;
use guidance::law::{Run, SimSettings};
use guidance::{MaProblem, Scenario, Strategy, ValueView};
use models::longitudinal::ma_oracle;

use super::{InItem, Results, StudyError};

/// Maneuvers the oracle enumerates from a state along the run (the study's
/// start needs 5; states later in the run need fewer).
const DEPTH: usize = 5;

/// One option of Eq. 2.2 at the decision that loses the goal.
struct Scored {
    label: u32,
    duration_s: f64,
    /// Cost plus the nominal table's value after it, s.
    table: f64,
    /// Cost plus the exact nominal cost-to-go after it, s (`inf`: none within the depth).
    exact_nominal: f64,
    /// Whether the reconfigured automaton can still reach the goal after it.
    reachable: bool,
}

/// The analysis of one test's greedy run; `None` when the run reaches the goal.
pub(super) struct DeadEnd {
    /// Decision index and time of the decision that loses the goal.
    pub decision: usize,
    pub t_s: f64,
    /// Label of the option the law took there.
    pub taken: u32,
    /// The options, by exact nominal score.
    options: Vec<Scored>,
}

impl DeadEnd {
    /// How much more than the option taken (which loses the goal) the best
    /// option that keeps the goal reachable scores under the exact nominal
    /// cost-to-go, s: positive when Eq. 2.2 with exact nominal values takes
    /// the dead end too. `None` when the option taken keeps the goal or no
    /// option does.
    pub(super) fn forced_margin(&self) -> Option<f64> {
        let taken = self.options.iter().find(|o| o.label == self.taken).filter(|o| !o.reachable)?;
        let kept = self.options.iter().filter(|o| o.reachable).map(|o| o.exact_nominal).fold(f64::INFINITY, f64::min);
        kept.is_finite().then_some(kept - taken.exact_nominal)
    }

    /// A markdown table of the options.
    pub(super) fn table(&self) -> String {
        let mut out = String::from(
            "| option (label) | duration s | cost + table J s | cost + exact nominal J s | goal reachable after it |\n\
             |---|---|---|---|---|\n",
        );
        for o in &self.options {
            let mark = if o.label == self.taken { " (taken)" } else { "" };
            let _ = writeln!(
                out,
                "| {}{mark} | {:.2} | {:.3} | {:.3} | {} |",
                o.label,
                o.duration_s,
                o.table,
                o.exact_nominal,
                if o.reachable { "yes" } else { "no" }
            );
        }
        out
    }
}

/// The exact reconfigured reachability of `(mode, s)` (trim index of `a`).
fn reachable(a: &Automaton, goal: usize, radius: f64, mode: usize, s: &[f64]) -> bool {
    ma_oracle(a, mode, [s[0], s[1]], goal, radius, DEPTH).is_some()
}

/// Fly the greedy law of `sc` from `start` at `s0` with every decision
/// recorded, and analyse its dead end.
pub(super) fn analyse(
    sc: &Scenario<'_>,
    start: automaton::TrimId,
    s0: &[f64],
    goal_trim: automaton::TrimId,
    radius: f64,
) -> Result<Option<DeadEnd>, StudyError> {
    let sim = SimSettings { record_all: true, ..sc.sim };
    let scenario = Scenario { sim, ..sc.clone() };
    let run: Run = scenario.fly(Strategy::Reconfigured, start, s0).in_item(super::longitudinal::STUDY, "greedy")?.run;
    if run.reached() {
        return Ok(None);
    }
    let (rcfg, nominal) = (sc.reconfigured.automaton(), sc.nominal.automaton());
    let goal_r = rcfg.trim_index(goal_trim).expect("goal trim kept");
    let goal_n = nominal.trim_index(goal_trim).expect("goal trim");
    // the last decision taken from a state that can still reach the goal
    let samples = &run.samples;
    let Some(k) = (0..samples.len().saturating_sub(1))
        .rev()
        .find(|&k| reachable(rcfg, goal_r, radius, samples[k].mode, &samples[k].state))
    else {
        return Ok(None);
    };
    let (mode, s) = (samples[k].mode, samples[k].state.clone());
    let map = guidance::ModeMap::between(nominal, rcfg);
    let view = ValueView::new(sc.nominal_vf.table, &map).with_rule(sc.nominal_vf.rule);
    let problem: &MaProblem<'_> = sc.reconfigured;
    let mut options = Vec::new();
    problem.actions(mode, &s, |a| {
        let to_n = nominal.matching_trim(&rcfg.trims()[a.to_mode]).expect("reconfigured trims are nominal ones");
        let exact = ma_oracle(nominal, to_n, [a.to_state[0], a.to_state[1]], goal_n, radius, DEPTH)
            .map_or(f64::INFINITY, |o| o.cost);
        options.push(Scored {
            label: a.label,
            duration_s: a.duration,
            table: a.cost + view.value(a.to_mode, a.to_state),
            exact_nominal: a.cost + exact,
            reachable: reachable(rcfg, goal_r, radius, a.to_mode, a.to_state),
        });
    });
    options.sort_by(|a, b| a.exact_nominal.total_cmp(&b.exact_nominal));
    Ok(Some(DeadEnd { decision: k, t_s: samples[k].t, taken: samples[k].label, options }))
}

/// The check and the report paragraph of one test's analysis.
pub(super) fn check(res: &mut Results, study: &str, table: &str, d: &DeadEnd, report: &mut String) {
    let margin = d.forced_margin();
    res.assert(
        study,
        &format!(
            "Table {table} greedy reconfigured: its dead end is forced (at the decision that loses the goal, every \
             option that keeps it scores more than the one taken under the exact nominal cost-to-go)"
        ),
        margin.is_some_and(|m| m > 0.0),
        format!(
            "decision {} at {:.2} s, taken label {}, margin {}",
            d.decision,
            d.t_s,
            d.taken,
            margin.map_or("none".into(), |m| format!("{m:.3} s"))
        ),
    );
    let _ = writeln!(
        report,
        "\nTable {table}, greedy reconfigured law: the last decision from a state that can still reach the goal \
         (exact reconfigured oracle, at most {DEPTH} maneuvers) is decision {} at {:.2} s. Its options, scored by the \
         table and by the exact nominal cost-to-go (oracle on the nominal automaton):\n\n{}",
        d.decision,
        d.t_s,
        d.table()
    );
}
