//! Relation consistency: random valid scene graphs survive PDDL round trips and stay valid;
//! each kind of corruption is rejected with its own reason; every scene in `problems/` is
//! valid and plans.

use apf::geometry::GeometryDb;
use apf::pddl::ast::{Atom, Formula, InitElement, Name, Problem};
use apf::pddl::{check_domain, check_problem, parse_domain, parse_problem, print_problem};
use apf::scene::random::RandomScene;
use apf::scene::{
    read_scene, violations, write_problem, NodeId, Pose2, PoseFluents, Relation, Scene, SceneError,
    SceneGraph, ValidityOptions, Violation, BUNDLED_DOMAIN,
};
use proptest::prelude::*;
use rand::rngs::ChaCha8Rng;
use rand::SeedableRng;
use std::path::Path;

fn database() -> GeometryDb {
    GeometryDb::bundled()
}

fn draw(seed: u64, objects: usize) -> SceneGraph {
    let options = RandomScene {
        objects,
        ..RandomScene::default()
    };
    options.draw(&database(), &mut ChaCha8Rng::seed_from_u64(seed))
}

fn scene_of(graph: SceneGraph) -> Scene {
    Scene {
        name: "random".into(),
        graph,
        goal: Formula::and(vec![]),
    }
}

fn round_trip(problem: &Problem) -> Result<Scene, SceneError> {
    let text = print_problem(problem);
    let parsed = parse_problem(&text).expect("printed problems parse");
    read_scene(&parsed, &database())
}

/// The problem a scene writes, with `edit` applied to its init.
fn corrupted(scene: &Scene, edit: impl FnOnce(&mut Vec<InitElement>)) -> Problem {
    let mut problem = write_problem(scene, &database(), PoseFluents::Include);
    edit(&mut problem.init);
    problem
}

fn atom(predicate: &str, args: &[&str]) -> InitElement {
    InitElement::Atom(Atom::new(
        Name::new(predicate),
        args.iter().map(|a| Name::new(*a)).collect(),
    ))
}

fn is_parent_fact(element: &InitElement, child: &str) -> bool {
    match element {
        InitElement::Atom(atom) => match atom.predicate.as_str() {
            "on" | "in" => atom.args[0].as_str() == child,
            "has" => atom.args[1].as_str() == child,
            _ => false,
        },
        _ => false,
    }
}

fn invalid(result: Result<Scene, SceneError>) -> Vec<Violation> {
    match result {
        Err(SceneError::Invalid(found)) => found,
        other => panic!("expected violations, got {other:?}"),
    }
}

/// Objects standing on the table (not held).
fn on_table(graph: &SceneGraph) -> Vec<NodeId> {
    graph
        .children(graph.table())
        .into_iter()
        .map(|(id, _)| id)
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn random_scenes_round_trip_through_pddl_and_stay_valid(seed in any::<u64>(), objects in 1usize..=8) {
        let database = database();
        let graph = draw(seed, objects);
        prop_assert!(graph.object_count() >= 1);
        let found = violations(&graph, &database, &ValidityOptions::default());
        prop_assert!(found.is_empty(), "drawn scene invalid: {found:?}");

        let scene = scene_of(graph);
        let problem = write_problem(&scene, &database, PoseFluents::Include);
        let domain = parse_domain(BUNDLED_DOMAIN).expect("the bundled domain parses");
        let errors: Vec<_> = check_problem(&domain, &problem).into_iter().filter(|d| d.is_error()).collect();
        prop_assert!(errors.is_empty(), "written problem does not check: {errors:?}");
        let back = round_trip(&problem).expect("a written scene reads back");
        prop_assert_eq!(&back.graph, &scene.graph);

        for id in back.graph.objects() {
            let Some((parent, Relation::On)) = back.graph.parent(id) else { continue };
            let child_z = back.graph.world_pose(id, &database).expect("known").translation.z;
            let parent_pose = back.graph.world_pose(parent, &database).expect("known");
            let top = database.get(back.graph.geometry_name(parent).expect("named")).expect("known")
                .top.expect("a parent with children on it has a top").z;
            let parent_top = (parent_pose * nalgebra::Point3::new(0.0, 0.0, top)).z;
            prop_assert!((child_z - parent_top).abs() < 1e-9, "{} at z {child_z}, parent top {parent_top}", back.graph.name(id));
        }
    }

    #[test]
    fn a_child_moved_off_its_support_is_not_supported(seed in any::<u64>(), objects in 1usize..=8, side in 0usize..4) {
        let database = database();
        let mut graph = draw(seed, objects);
        let Some(&victim) = on_table(&graph).first() else { return Ok(()) };
        let table = database.get("table-top").expect("bundled").size;
        let (dx, dy) = [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)][side];
        let mut pose = graph.pose(victim).expect("an object");
        pose.x = dx * (table.x / 2.0 + 0.05);
        pose.y = dy * (table.y / 2.0 + 0.05);
        graph.set_pose(victim, pose).expect("an object");
        let name = graph.name(victim).to_string();
        let found = violations(&graph, &database, &ValidityOptions::default());
        prop_assert!(found.iter().any(|v| matches!(v, Violation::NotSupported { object, .. } if *object == name)), "{found:?}");
    }

    #[test]
    fn two_overlapping_objects_interpenetrate(seed in any::<u64>(), objects in 1usize..=8) {
        let database = database();
        let mut graph = draw(seed, objects);
        let Some(&victim) = on_table(&graph).first() else { return Ok(()) };
        let geometry = graph.geometry_name(victim).expect("an object").to_string();
        let pose = graph.pose(victim).expect("an object");
        let table = graph.table();
        graph.add_object("intruder", &geometry, table, Relation::On, pose).expect("fresh name");
        let name = graph.name(victim).to_string();
        let found = violations(&graph, &database, &ValidityOptions::default());
        prop_assert!(found.iter().any(|v| matches!(v, Violation::Interpenetration { first, second, .. }
            if (*first == name && second == "intruder") || (first == "intruder" && *second == name))), "{found:?}");
    }

    #[test]
    fn a_relation_cycle_is_rejected(seed in any::<u64>(), objects in 1usize..=8) {
        let graph = draw(seed, objects);
        let Some(&root) = on_table(&graph).first() else { return Ok(()) };
        // The deepest object on or in `root` (root itself when nothing is), made root's parent.
        let mut deepest = root;
        while let Some(&(child, _)) = graph.children(deepest).first() { deepest = child; }
        let (root_name, deepest_name) = (graph.name(root).to_string(), graph.name(deepest).to_string());
        let container = database().get(graph.geometry_name(deepest).expect("an object")).expect("known").is_container();
        let scene = scene_of(graph);
        let problem = corrupted(&scene, |init| {
            init.retain(|e| !is_parent_fact(e, &root_name));
            init.push(atom(if container { "in" } else { "on" }, &[&root_name, &deepest_name]));
        });
        let found = invalid(read_scene(&problem, &database()));
        prop_assert!(found.iter().any(|v| matches!(v, Violation::Cycle { objects } if objects.contains(&root_name))), "{found:?}");
    }

    #[test]
    fn two_parents_are_rejected(seed in any::<u64>(), objects in 2usize..=8) {
        let graph = draw(seed, objects);
        let names: Vec<String> = graph.objects().map(|id| graph.name(id).to_string()).collect();
        let Some(child) = names.first().cloned() else { return Ok(()) };
        let scene = scene_of(graph);
        let problem = corrupted(&scene, |init| init.push(atom("has", &["pr2", &child])));
        let found = invalid(read_scene(&problem, &database()));
        let parents_already = scene.graph.parent(scene.graph.find(&child).expect("named")).map(|(_, r)| r);
        if parents_already == Some(Relation::Has) {
            // The same fact twice is one fact: nothing to reject on this draw.
            return Ok(());
        }
        prop_assert!(found.iter().any(|v| matches!(v, Violation::TwoParents { object, parents } if *object == child && parents.len() == 2)), "{found:?}");
    }

    #[test]
    fn clear_on_a_supporting_object_is_rejected(seed in any::<u64>(), objects in 2usize..=8) {
        let graph = draw(seed, objects);
        let Some(support) = graph.objects().find(|id| !graph.is_clear(*id)) else { return Ok(()) };
        let name = graph.name(support).to_string();
        let scene = scene_of(graph);
        let problem = corrupted(&scene, |init| init.push(atom("clear", &[&name])));
        let found = invalid(read_scene(&problem, &database()));
        prop_assert!(found.iter().any(|v| matches!(v, Violation::ClearButSupporting { object, .. } if *object == name)), "{found:?}");
    }

    #[test]
    fn two_objects_in_one_hand_are_rejected(seed in any::<u64>(), objects in 2usize..=8) {
        let graph = draw(seed, objects);
        // Two clear objects standing on the table (whose `clear` facts nothing else depends
        // on), moved into the robot's hand.
        let free: Vec<String> = on_table(&graph).into_iter().filter(|id| graph.is_clear(*id))
            .map(|id| graph.name(id).to_string()).take(2).collect();
        let [first, second] = free.as_slice() else { return Ok(()) };
        let scene = scene_of(graph);
        let problem = corrupted(&scene, |init| {
            init.retain(|e| !is_parent_fact(e, first) && !is_parent_fact(e, second));
            init.retain(|e| !matches!(e, InitElement::Atom(a) if a.predicate.as_str() == "handempty"));
            init.push(atom("has", &["pr2", first]));
            init.push(atom("has", &["pr2", second]));
        });
        // Reading succeeds (a hand that already held something now holds three): the overfull
        // hand is a matter of validity.
        let scene = read_scene(&problem, &database()).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let found = violations(&scene.graph, &database(), &ValidityOptions::default());
        prop_assert!(found.iter().any(|v| matches!(v, Violation::HandOverfull { robot, objects } if robot == "pr2" && objects.contains(first) && objects.contains(second))), "{found:?}");
    }
}

#[test]
fn two_objects_in_one_hand_read_from_pddl_overfill_it() {
    let text = "(define (problem held) (:domain tabletop)
      (:objects table - table pr2 - robot table-top block-6cm - shape b1 b2 - solid)
      (:init (geometry table table-top) (geometry b1 block-6cm) (geometry b2 block-6cm)
             (has pr2 b1) (has pr2 b2) (clear b1) (clear b2)
             (= (x b1) 0) (= (y b1) 0) (= (x b2) 0) (= (y b2) 0))
      (:goal (and)))";
    let scene = read_scene(&parse_problem(text).expect("parses"), &database()).expect("reads");
    let found = violations(&scene.graph, &database(), &ValidityOptions::default());
    assert!(
        matches!(found.as_slice(), [Violation::HandOverfull { robot, objects }] if robot == "pr2" && objects == &["b1", "b2"]),
        "{found:?}"
    );
}

fn tabletop_problems() -> Vec<std::path::PathBuf> {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems");
    let mut found: Vec<_> = std::fs::read_dir(&folder)
        .expect("problems/ exists")
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|path| path.extension().is_some_and(|e| e == "pddl"))
        .collect();
    found.sort();
    found
}

#[test]
fn every_problem_is_a_valid_scene_that_plans_and_validates() {
    use apf::pddl::planner::{solve, Options};
    use apf::pddl::search::Outcome;
    use apf::pddl::validate::{validate, Verdict};
    let domain = parse_domain(BUNDLED_DOMAIN).expect("the bundled domain parses");
    assert!(
        check_domain(&domain).is_empty(),
        "tabletop.pddl checks clean"
    );
    let problems = tabletop_problems();
    assert!(problems.len() >= 6, "the paper's six scenes");
    for path in problems {
        let text = std::fs::read_to_string(&path).expect("readable");
        let problem = parse_problem(&text).expect("parses");
        let diagnostics = check_problem(&domain, &problem);
        assert!(
            diagnostics.is_empty(),
            "{}: {diagnostics:?}",
            path.display()
        );
        let scene =
            read_scene(&problem, &database()).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let found = violations(&scene.graph, &database(), &ValidityOptions::default());
        assert!(found.is_empty(), "{}: {found:?}", path.display());
        let solution = solve(&domain, &problem, &Options::default()).expect("plans");
        assert_eq!(solution.outcome, Outcome::Solved, "{}", path.display());
        assert!(
            matches!(
                validate(&domain, &problem, &solution.plan),
                Verdict::Valid { .. }
            ),
            "{}",
            path.display()
        );
        // The symbolic task is the same task: same optimal plan length.
        let symbolic = write_problem(&scene, &database(), PoseFluents::Omit);
        let symbolic_domain = apf::scene::symbolic_domain(&domain);
        let again = solve(&symbolic_domain, &symbolic, &Options::default()).expect("plans");
        assert_eq!(
            again.plan.steps.len(),
            solution.plan.steps.len(),
            "{}",
            path.display()
        );
    }
}

/// Fast Downward plans the symbolic task `apf scene --symbolic` writes, and apf's validator
/// accepts its plans on the full problem. Runs where `FAST_DOWNWARD` names `fast-downward.py`
/// (CI installs it from PyPI); elsewhere it says why it did nothing.
#[test]
fn fast_downward_plans_the_symbolic_scenes() {
    let Some(driver) = std::env::var_os("FAST_DOWNWARD") else {
        eprintln!("FAST_DOWNWARD is not set: Fast Downward not run (CI sets it)");
        return;
    };
    let work = std::env::temp_dir().join(format!("apf-fd-{}", std::process::id()));
    std::fs::create_dir_all(&work).expect("temp dir");
    let domain = parse_domain(BUNDLED_DOMAIN).expect("parses");
    let domain_path = work.join("domain.pddl");
    std::fs::write(
        &domain_path,
        apf::pddl::print_domain(&apf::scene::symbolic_domain(&domain)),
    )
    .expect("writable");
    for path in tabletop_problems() {
        let problem =
            parse_problem(&std::fs::read_to_string(&path).expect("readable")).expect("parses");
        let scene = read_scene(&problem, &database()).expect("reads");
        let symbolic_path = work.join("problem.pddl");
        std::fs::write(
            &symbolic_path,
            print_problem(&write_problem(&scene, &database(), PoseFluents::Omit)),
        )
        .expect("writable");
        let plan_path = work.join("plan");
        let _ = std::fs::remove_file(&plan_path);
        let status = std::process::Command::new("python3")
            .arg(&driver)
            .arg("--plan-file")
            .arg(&plan_path)
            .arg(&domain_path)
            .arg(&symbolic_path)
            .args(["--search", "astar(hmax())"])
            .current_dir(&work)
            .output()
            .expect("python3 runs");
        assert!(
            status.status.success(),
            "{}: Fast Downward failed:\n{}",
            path.display(),
            String::from_utf8_lossy(&status.stdout)
        );
        let plan =
            apf::pddl::plan::parse_plan(&std::fs::read_to_string(&plan_path).expect("a plan"))
                .expect("an IPC plan");
        let verdict = apf::pddl::validate::validate(&domain, &problem, &plan);
        assert!(
            matches!(verdict, apf::pddl::validate::Verdict::Valid { .. }),
            "{}: {verdict:?}",
            path.display()
        );
    }
    let _ = std::fs::remove_dir_all(&work);
}

/// A draw that once held two cans 45 mm into each other (proptest found it): parry measured
/// their overlap as 0.2 mm in one order of the pair, so the draw let them be.
#[test]
fn a_crowded_draw_keeps_its_cans_apart() {
    let database = database();
    let graph = draw(17640810896193986352, 6);
    let found = violations(&graph, &database, &ValidityOptions::default());
    assert!(found.is_empty(), "drawn scene invalid: {found:?}");
}

/// Support and containment use the real outlines: a can is a disc, not its bounding square
/// turned with its yaw.
#[test]
fn a_can_is_round_in_a_bowl_and_under_a_block() {
    let database = database();
    let mut graph = SceneGraph::new("table", "table-top");
    let table = graph.table();
    let bowl = graph
        .add_object("bowl", "bowl-16cm", table, Relation::On, Pose2::default())
        .expect("fresh name");
    // 3 mm clear of the bowl's inner wall, turned by 45°: a disc does not reach the wall.
    let clear = 0.072 - 0.033 - 0.003;
    graph
        .add_object(
            "can",
            "can-330ml",
            bowl,
            Relation::In,
            Pose2::new(clear, 0.0, 0.785),
        )
        .expect("fresh name");
    assert_eq!(
        violations(&graph, &database, &ValidityOptions::default()),
        vec![]
    );

    let mut graph = SceneGraph::new("table", "table-top");
    let table = graph.table();
    let can = graph
        .add_object("can", "can-330ml", table, Relation::On, Pose2::default())
        .expect("fresh name");
    // On the diagonal, 10.8 mm past the lid's rim: inside the lid's bounding square, off the lid.
    let off = (0.033 + 0.0108) / 2f64.sqrt();
    graph
        .add_object(
            "block",
            "block-6cm",
            can,
            Relation::On,
            Pose2::new(off, off, 0.0),
        )
        .expect("fresh name");
    let found = violations(&graph, &database, &ValidityOptions::default());
    assert!(
        matches!(found.as_slice(), [Violation::NotSupported { overshoot, .. }] if (overshoot - 0.0108).abs() < 0.001),
        "{found:?}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// The bounding-box shortcut of `penetrates` never changes a verdict: it says "penetrates"
    /// exactly when the contact queries over every pair of parts read deeper than the
    /// tolerance, for every pair of geometries of the database, upright and turned, near,
    /// touching, stacked and apart.
    #[test]
    fn the_penetration_shortcut_equals_the_contact_queries(
        first in 0usize..64, second in 0usize..64,
        x in -0.15f64..0.15, y in -0.15f64..0.15, z in -0.12f64..0.12,
        yaw_a in -3.2f64..3.2, yaw_b in -3.2f64..3.2, tolerance in 0.0f64..0.004,
    ) {
        use apf::geometry::collision::{penetrates, penetration};
        use nalgebra::{Isometry3, Vector3};
        let database = database();
        let geometries: Vec<_> = database.iter().collect();
        let (a, b) = (geometries[first % geometries.len()], geometries[second % geometries.len()]);
        let pose_a = Isometry3::new(Vector3::zeros(), Vector3::z() * yaw_a);
        let pose_b = Isometry3::new(Vector3::new(x, y, z), Vector3::z() * yaw_b);
        prop_assert_eq!(
            penetrates(&pose_a, a, &pose_b, b, tolerance),
            penetration(&pose_a, a, &pose_b, b) > tolerance,
            "{} and {} at ({}, {}, {})", a.name, b.name, x, y, z
        );
    }
}
