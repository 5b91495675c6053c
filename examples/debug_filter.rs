use apf::filter::evaluation::{known_objects, structure_of};
use apf::filter::{Belief, FilterConfig, Model};
use apf::geometry::GeometryDb;
use apf::render::Renderer;
use apf::scene::read_scene;
use apf::sensor::{Camera, KinectNoise};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let database = GeometryDb::bundled();
    let camera = Camera::kinect_pr2();
    let problem = apf::pddl::parse_problem(&std::fs::read_to_string(&args[1]).unwrap()).unwrap();
    let truth = read_scene(&problem, &database).unwrap().graph;
    let seed: u64 = args[2].parse().unwrap();
    let config = FilterConfig {
        seed,
        ..FilterConfig::default()
    };
    let full = Renderer::new(camera, &database, "table-top").unwrap();
    let obs = KinectNoise::default()
        .apply(&full.render_scene(&truth, &database), &camera, seed)
        .downsampled(config.downsample);
    let working = Renderer::new(
        camera.downsampled(config.downsample),
        &database,
        "table-top",
    )
    .unwrap();
    let objects = known_objects(&truth);
    let robots = vec!["pr2".to_string()];
    let model = Model::new(
        objects.clone(),
        robots.clone(),
        &database,
        "table-top",
        working,
        config.validity,
    )
    .unwrap();
    let true_class = structure_of(&truth, &objects, &robots).class_key(&objects);
    println!("truth: {true_class}");
    let mut belief = Belief::new(model, config, obs).unwrap();
    let est = belief.run(|s| {
        println!(
            "it {} map {:.3} spread {:.4} {} ",
            s.iteration, s.map_probability, s.spread, s.map_class
        )
    });
    for g in est.posterior.iter().take(4) {
        println!(
            "  {:.4} ev {:.1} n {} {}",
            g.probability, g.log_evidence, g.particles, g.class
        );
    }
    for o in &est.objects {
        println!(
            "  {} {:?} {:?} world {:?}",
            o.name, o.parent, o.pose, o.world
        );
    }
    for id in truth.objects() {
        println!(
            "  truth {} {:?}",
            truth.name(id),
            truth.world_pose(id, &database).unwrap().translation.vector
        );
    }
}
