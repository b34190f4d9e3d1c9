//! [`tune`](super::tune) with the candidates evaluated elsewhere, a
//! generation at a time: the same search and the same result, for a
//! cluster that evaluates a generation's candidates side by side.
//!
//! The CMA-ES crate evaluates one point at a time and keeps its state
//! private, so a generation's points are found by replaying the search
//! from its start with the costs known so far: the points of a generation
//! depend only on the costs of the generations before it, and the first
//! generation with a point not yet costed is the next batch. The last
//! replay, with every cost known, is exactly the sequential search: its
//! result and its history (in evaluation order) are those of `tune`.

use super::{
    best_point, check_objective, finish, gains_of, penalised, search, search_space, Evaluation,
    TuneRequest, TuneResult,
};
use crate::error::StudyError;
use std::cell::RefCell;
use std::collections::HashMap;

/// Evaluates candidates (gains in [`search_space`] order), in order.
pub type EvaluateBatch<'a> = dyn FnMut(&[Vec<f64>]) -> Result<Vec<Evaluation>, StudyError> + 'a;

fn key(u: &[f64]) -> Vec<u64> {
    u.iter().map(|x| x.to_bits()).collect()
}

/// Where a replay of the search stopped.
enum Replay {
    /// The first generation with points not costed yet: those points.
    Needs(Vec<Vec<f64>>),
    /// Every cost known: the best point and the costs in evaluation order.
    Done(Vec<f64>, Vec<f64>),
}

/// One replay of the search with the costs of `known`.
fn replay(
    req: &TuneRequest,
    dim: usize,
    known: &HashMap<Vec<u64>, f64>,
) -> Result<Replay, StudyError> {
    let missing = RefCell::new(Vec::new());
    let history = RefCell::new(Vec::new());
    let objective = |u: &cmaes::DVector<f64>| -> f64 {
        match known.get(&key(u.as_slice())) {
            Some(&c) => {
                history.borrow_mut().push(c);
                c
            }
            None => {
                missing.borrow_mut().push(u.as_slice().to_vec());
                // A stand-in: this replay ends with the generation.
                0.0
            }
        }
    };
    let mut state = search(req, dim, objective)
        .map_err(|e| StudyError::Options(format!("tune: cannot start CMA-ES: {e:?}")))?;
    loop {
        let done = state.next();
        if !missing.borrow().is_empty() {
            return Ok(Replay::Needs(missing.take()));
        }
        if let Some(data) = done {
            return Ok(Replay::Done(best_point(data, dim), history.take()));
        }
    }
}

/// [`tune`](super::tune) with every evaluation done by `evaluate`, a
/// generation's candidates in one call; `tick(evaluations so far)` after
/// each call. The result equals `tune`'s for the same request.
pub fn tune_batched(
    req: &TuneRequest,
    evaluate: &mut EvaluateBatch,
    tick: &mut dyn FnMut(usize),
) -> Result<TuneResult, StudyError> {
    check_objective(req)?;
    super::check_training(req.scenarios, req.seeds)?;
    super::space::check_start(req.base, req.kind)?;
    let space = search_space(req.base, req.kind);
    let one = |evaluate: &mut EvaluateBatch, gains: Vec<f64>| -> Result<Evaluation, StudyError> {
        evaluate(&[gains])?
            .pop()
            .ok_or_else(|| StudyError::Evaluation("evaluate: returned no evaluation".into()))
    };
    let initial: Vec<f64> = space.iter().map(|g| g.initial).collect();
    let before = one(evaluate, initial.clone())?;
    let mut known: HashMap<Vec<u64>, f64> = HashMap::new();
    let (best_u, history) = loop {
        match replay(req, space.len(), &known)? {
            Replay::Done(best, history) => break (best, history),
            Replay::Needs(points) => {
                let candidates: Vec<(Vec<f64>, f64)> =
                    points.iter().map(|u| gains_of(&space, u)).collect();
                let gains: Vec<Vec<f64>> = candidates.iter().map(|(g, _)| g.clone()).collect();
                let scored = evaluate(&gains)?;
                if scored.len() != points.len() {
                    return Err(StudyError::Evaluation(format!(
                        "evaluate: returned {} evaluations for {} candidates",
                        scored.len(),
                        points.len()
                    )));
                }
                for ((u, (_, outside)), e) in points.iter().zip(&candidates).zip(scored) {
                    known.insert(key(u), penalised(e.cost, *outside));
                }
                tick(known.len());
            }
        }
    };
    finish(
        space,
        (initial, before),
        &best_u,
        |gains| one(evaluate, gains.to_vec()),
        history,
    )
}

#[cfg(test)]
mod tests {
    use super::super::{evaluate_gains, tune, Objective};
    use super::*;
    use hsmc_core::controllers::ControllerKind;
    use hsmc_core::reference::Scenario;
    use hsmc_sim::config::Config;

    /// The batched search evaluates whole generations, yet its result and
    /// its history, evaluation by evaluation, are the sequential search's.
    #[test]
    fn batched_tuning_is_the_sequential_tuning() {
        let base = Config::default();
        let req = TuneRequest {
            base: &base,
            kind: ControllerKind::Ihsmc,
            scenarios: &[Scenario::Setpoint],
            seeds: &[0],
            objective: Objective::Rmse,
            budget: 24,
            seed: 3,
        };
        let sequential = tune(&req, &|_, _| {}).unwrap();
        let mut batches = Vec::new();
        let mut local = |gains: &[Vec<f64>]| -> Result<Vec<Evaluation>, StudyError> {
            batches.push(gains.len());
            gains
                .iter()
                .map(|g| {
                    evaluate_gains(
                        req.base,
                        req.kind,
                        g,
                        req.scenarios,
                        req.seeds,
                        req.objective,
                    )
                    .map_err(StudyError::from)
                })
                .collect()
        };
        let batched = tune_batched(&req, &mut local, &mut |_| {}).unwrap();
        assert_eq!(batched.best, sequential.best);
        assert_eq!(batched.before, sequential.before);
        assert_eq!(batched.after, sequential.after);
        assert_eq!(batched.history, sequential.history);
        // The start, whole generations of the population size (the budget
        // is checked after a generation), the result.
        let lambda = batches[1];
        assert!(lambda > 1, "{batches:?}");
        assert_eq!(batches.first(), Some(&1));
        assert_eq!(batches.last(), Some(&1));
        assert!(batches[1..batches.len() - 1].iter().all(|&n| n == lambda));
        assert_eq!(batched.history.len(), (batches.len() - 2) * lambda);
        assert!(batched.history.len() >= 24);
    }
}
