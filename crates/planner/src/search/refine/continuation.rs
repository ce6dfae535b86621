//! `search.continuation`: refine the basins on the task with a relaxed force limit, then
//! refine the lowest of those points again on the task itself.
//!
//! Where the best paths pass close to poses whose static forces exceed `f_max` (on
//! `time-optimal`, near the singularity that the straight start–goal line crosses), the
//! feasible part of their class is a thin sheet beside a cliff of the penalty, and a
//! refinement from outside it rarely lands on it. With `f_max` raised by
//! `f_max_factor` the class is wide, and its relaxed optimum lies just beside the
//! feasible sheet (docs/log/planner.md, "Continuation from a relaxed force limit"). A short
//! run on the task itself then only has to step onto it, which the penalty of a path
//! with no timing guides (`model/relaxation.rs`). With `swarm_f_max_factor` the swarms
//! that find the basins price a relaxed limit too (`search/global.rs`): where the swarms'
//! bests under the task's limit all lie outside the fast class, no refinement from them
//! reaches it (docs/log/planner.md, "Relaxed swarms").

/// The indices of the `n` lowest of `costs` (ties: the earlier), lowest first.
pub(super) fn lowest(costs: &[f64], n: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]));
    order.truncate(n);
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lowest_come_first_and_ties_keep_the_earlier() {
        assert_eq!(lowest(&[3.0, 1.0, 2.0, 1.0], 3), [1, 3, 2]);
        assert_eq!(lowest(&[3.0, 1.0], 5), [1, 0]);
        assert_eq!(lowest(&[f64::NAN, 1.0], 1), [1]);
    }
}
