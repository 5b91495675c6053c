use apf::agent::trial::trial;
use apf::agent::AgentConfig;
use apf::geometry::GeometryDb;
use apf::pddl::parse_domain;
use apf::scene::{read_scene, Pose2, BUNDLED_DOMAIN};
use apf::sensor::Camera;
use apf::sim::{SimConfig, Surprise};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let database = GeometryDb::bundled();
    let domain = parse_domain(BUNDLED_DOMAIN).unwrap();
    let scene = read_scene(
        &apf::pddl::parse_problem(&std::fs::read_to_string(&args[1]).unwrap()).unwrap(),
        &database,
    )
    .unwrap();
    let seed: u64 = args[2].parse().unwrap();
    let surprise = args.get(3).is_some();
    let sim = SimConfig {
        seed,
        failure_rate: if surprise { 0.0 } else { 0.2 },
        surprises: if surprise {
            vec![Surprise {
                step: 1,
                name: "newbowl".into(),
                geometry: "bowl-16cm".into(),
                pose: Pose2::new(0.2, 0.15, 0.0),
            }]
        } else {
            vec![]
        },
        ..SimConfig::default()
    };
    let r = trial(&scene, &domain, &database, Camera::kinect_pr2(), sim, &AgentConfig::default(), &mut |rec, _, _| {
        println!("step {} p {:.3} conv {} it {} holds {} replanned {} action {:?} ok {:?}\n   est {}", rec.step, rec.probability, rec.converged, rec.iterations, rec.goal_holds, rec.replanned, rec.action, rec.action_succeeded, rec.estimate); for a in &rec.alternatives { println!("      {:.4} {:.1} {}", a.1, a.2, a.0); }
    }).unwrap();
    println!("{:?}\n{}", r.events, r.outcome.message);
}
