//! Plan grasps of the sphere, store them in a database file, list the Pareto grasps from it,
//! draw the front: `cargo run --release --example quickstart [DIR]`.
use graspswarm::db::{Database, GraspQuery};
use graspswarm::plot::{render, FrontFigure, Size};
use graspswarm::{hand::Hand, object::Object, plan::Planner, quality::Metric};

fn main() -> graspswarm::Result<()> {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or(".".into()));
    let mut db = Database::open(dir.join("quickstart.db"))?;
    let (hand, sphere) = (
        Hand::from_name_or_file("human")?,
        Object::builtin("sphere")?,
    );
    let outcome = Planner::new(hand, sphere)
        .objectives([Metric::Stability, Metric::Mngf])
        .seed(1)
        .run_into(&mut db)?;
    let feasible = outcome.stats.feasible;
    println!("run {:?}: {feasible} feasible grasps", outcome.run);
    let grasps = db.grasp_records(&GraspQuery::of_object("sphere").pareto_only())?;
    for g in &grasps {
        let value = |m: &str| g.metric(m).unwrap_or_default();
        let (s, f, id) = (value("stability"), value("mngf"), g.id.unwrap_or(0));
        println!("grasp {id}: stability {s:.4}, mngf {f:.4} N");
    }
    let front = FrontFigure::from_records("Pareto grasps", &grasps, &["stability", "mngf"]);
    render(&front, &dir.join("quickstart-front.png"), Size::default())
}
