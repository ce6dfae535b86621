//! Multi-basin refinement (`search.basins`, issue 9): the swarm's particles end in
//! different local optima (on the varied-orientation tasks the legs pass on different
//! sides of each other), and the best one at the end of the swarm is not always the one
//! that refines best. So the global stage refines the swarm's best and the next-best
//! *distinct* personal bests (or, when the task keeps the swarm's archive,
//! `optimizer.archive`, its members: the best distinct points of the whole run), and
//! keeps the best refined point (search/refine.rs).

/// Two personal bests are distinct when some decision coordinate differs by at least this
/// fraction of its box width (the largest box-normalised coordinate difference). The
/// refinement's initial step is 2 % of each width (`refine.sigma`) and its samples seldom
/// go beyond 2–3 steps, so points closer than 5 % would mostly refine into the same
/// optimum and spend a refinement twice on one basin.
pub(crate) const BASIN_SEPARATION: f64 = 0.05;

/// The start points of the refinements: the swarm's best first, then the personal bests
/// in the order of their costs (ties by particle index; infinite costs left out), each
/// taken when it lies at least [`BASIN_SEPARATION`] from every point taken before, until
/// there are `k`. Fewer when the swarm has fewer distinct optima; `k = 1` is the swarm's
/// best alone. Distance is measured in the first `coordinates` coordinates only
/// ([`Problem::shape_coordinates`](crate::model::problem::Problem::shape_coordinates): a `t_f` that the
/// shape decides does not make two points distinct).
pub(crate) fn distinct_starts(
    swarm: &pso::PsoResult,
    bounds: &pso::Bounds,
    k: usize,
    coordinates: usize,
) -> Vec<Vec<f64>> {
    let mut starts = vec![swarm.best_position.clone()];
    if k <= 1 {
        return starts;
    }
    // The swarm's archive of distinct points visited during the run when it kept one
    // (`optimizer.archive`), else its final personal bests.
    let candidates = if swarm.archive.is_empty() {
        &swarm.personal_bests
    } else {
        &swarm.archive
    };
    let mut order: Vec<&pso::PersonalBest> =
        candidates.iter().filter(|p| p.cost.is_finite()).collect();
    // A stable sort keeps particle order among equal costs.
    order.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    let n = coordinates.min(bounds.dim());
    for p in order {
        if starts.len() >= k {
            break;
        }
        if starts
            .iter()
            .all(|s| bounds.normalised_distance(&s[..n], &p.position[..n]) >= BASIN_SEPARATION)
        {
            starts.push(p.position.clone());
        }
    }
    starts
}

#[cfg(test)]
mod tests {
    use super::*;
    use task::Task;

    fn result(best: usize, bests: &[(Vec<f64>, f64)]) -> pso::PsoResult {
        let bounds = pso::Bounds::uniform(2, 0.0, 1.0).unwrap();
        let s = pso::Settings {
            particles: 2,
            max_iterations: 0,
            ..pso::Settings::default()
        };
        let mut r = pso::Solver::new(&s, &bounds)
            .run(&|x: &[f64]| x[0])
            .unwrap();
        r.personal_bests = bests
            .iter()
            .map(|(position, cost)| pso::PersonalBest {
                position: position.clone(),
                cost: *cost,
            })
            .collect();
        r.best_position = bests[best].0.clone();
        r.best_cost = bests[best].1;
        r
    }

    #[test]
    fn picks_the_best_then_distinct_ones_in_cost_order() {
        // Box [0, 10] × [0, 1]: 5 % is 0.5 in x and 0.05 in y.
        let bounds = pso::Bounds::new(vec![0.0, 0.0], vec![10.0, 1.0]).unwrap();
        let bests = vec![
            (vec![5.0, 0.5], 3.0),           // 0
            (vec![1.0, 0.5], 1.0),           // 1: the best
            (vec![1.4, 0.52], 1.5),          // 2: within 5 % of 1 in both coordinates
            (vec![1.0, 0.56], 2.0),          // 3: 6 % of y away from 1: distinct
            (vec![9.0, 0.1], f64::INFINITY), // 4: infinite, never taken
            (vec![5.0, 0.5], 3.0),           // 5: a duplicate of 0
        ];
        let r = result(1, &bests);
        assert_eq!(distinct_starts(&r, &bounds, 1, 2), vec![vec![1.0, 0.5]]);
        assert_eq!(
            distinct_starts(&r, &bounds, 2, 2),
            vec![vec![1.0, 0.5], vec![1.0, 0.56]]
        );
        // Asking for more than there are gives the distinct finite ones.
        assert_eq!(
            distinct_starts(&r, &bounds, 10, 2),
            vec![vec![1.0, 0.5], vec![1.0, 0.56], vec![5.0, 0.5]]
        );
    }

    #[test]
    fn a_coordinate_left_out_does_not_make_points_distinct() {
        // The second coordinate plays t_f: the two points differ in it only.
        let bounds = pso::Bounds::new(vec![0.0, 0.0], vec![1.0, 1.0]).unwrap();
        let r = result(0, &[(vec![0.5, 0.1], 1.0), (vec![0.5, 0.9], 2.0)]);
        assert_eq!(distinct_starts(&r, &bounds, 4, 2).len(), 2);
        assert_eq!(distinct_starts(&r, &bounds, 4, 1), vec![vec![0.5, 0.1]]);
    }

    #[test]
    fn the_swarm_archive_replaces_the_personal_bests_when_it_was_kept() {
        let bounds = pso::Bounds::new(vec![0.0, 0.0], vec![1.0, 1.0]).unwrap();
        // Final personal bests all in one place; the archive holds a second region.
        let mut r = result(0, &[(vec![0.5, 0.5], 1.0), (vec![0.51, 0.5], 1.1)]);
        assert_eq!(distinct_starts(&r, &bounds, 4, 2).len(), 1);
        r.archive = vec![
            pso::PersonalBest {
                position: vec![0.5, 0.5],
                cost: 1.0,
            },
            pso::PersonalBest {
                position: vec![0.1, 0.9],
                cost: 3.0,
            },
        ];
        assert_eq!(
            distinct_starts(&r, &bounds, 4, 2),
            vec![vec![0.5, 0.5], vec![0.1, 0.9]]
        );
    }

    #[test]
    fn option_is_validated_naming_the_field() {
        let robot = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../data/robots/chapter-no-spin.json");
        // A task with `extra` (a key and its value) added.
        let with = |extra: String| {
            let text = format!(
                r#"{{"robot": "{}", "start": [1.6, 0.2, 0.6, 0, 0, 0],
                    "goal": [0.8, 0.1, 0.4, 0, 0, 0], {extra}}}"#,
                robot.display()
            );
            Task::parse(&text).and_then(|t| t.validate().map(|()| t))
        };
        let task = |basins: &str| with(format!(r#""search": {{"basins": {basins}}}"#));
        assert_eq!(task("4").unwrap().search.basins, 4);
        for bad in ["0", "65"] {
            match task(bad) {
                Err(task::TaskError::Invalid { field, .. }) => assert_eq!(field, "search.basins"),
                other => panic!("{bad}: {other:?}"),
            }
        }
        assert!(task("-1").unwrap_err().to_string().contains("basins"));
        // Independent swarms (`search.starts`): the same range, the field named.
        let starts = |k: &str| with(format!(r#""search": {{"starts": {k}}}"#));
        assert_eq!(starts("12").unwrap().search.starts, 12);
        assert_eq!(with(String::from(r#""seed": 1"#)).unwrap().search.starts, 1);
        for bad in ["0", "65"] {
            match starts(bad) {
                Err(task::TaskError::Invalid { field, .. }) => assert_eq!(field, "search.starts"),
                other => panic!("{bad}: {other:?}"),
            }
        }
        // The swarm's archive: the planner's cap, and pso's own checks, name the field.
        let archive = |a: &str| with(format!(r#""optimizer": {{"archive": {a}}}"#));
        let kept = archive(r#"{"capacity": 16, "separation": 0.3}"#).unwrap();
        assert_eq!(kept.optimizer.archive.map(|a| a.capacity), Some(16));
        match archive(r#"{"capacity": 1025, "separation": 0.3}"#) {
            Err(task::TaskError::Invalid { field, .. }) => {
                assert_eq!(field, "optimizer.archive.capacity")
            }
            other => panic!("{other:?}"),
        }
        for bad in [
            r#"{"capacity": 0, "separation": 0.3}"#,
            r#"{"capacity": 4, "separation": 0}"#,
        ] {
            let e = archive(bad).unwrap_err().to_string();
            assert!(e.contains("archive."), "{bad}: {e}");
        }
    }
}
