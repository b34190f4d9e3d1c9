//! Prints the table of `hsmc_studies::published` recomputed (scenario 1 from the
//! shared folder's reference/scenario1, 2 and 3 from the paper preset).
use hsmc_core::controllers::ControllerKind;
use hsmc_core::reference::Scenario;
use hsmc_studies::published::{from_curves, resimulate, RESIMULATION_SEEDS};

fn main() {
    let dir = hsmc_sim::shared::published_curves_dir();
    let seeds: Vec<u64> = RESIMULATION_SEEDS.collect();
    let order = [
        ControllerKind::Ahsmc,
        ControllerKind::Ihsmc,
        ControllerKind::Chsmc,
        ControllerKind::Pid,
        ControllerKind::Sosmc,
    ];
    for s in Scenario::ALL {
        println!("{}", s.name());
        for k in order {
            let v = if s == Scenario::Setpoint {
                from_curves(&dir, k).expect("published curves")
            } else {
                resimulate(s, k, &seeds).expect("paper preset")
            };
            println!(
                "        [{:.4}, {:.4}, {:.4}, {:.4}], // {}",
                v[0],
                v[1],
                v[2],
                v[3],
                k.name()
            );
        }
    }
}
