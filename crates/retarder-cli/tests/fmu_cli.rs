//! `retarder fmu`: the FMU's contents, and its refusals (the vehicle level, a file that is not
//! ours, a name without .fmu). FMPy's checks of the FMU itself are in python/tests/test_fmu.py.

mod common;
use common::{examples, run, stderr};
use std::io::Read;

fn entries(path: &std::path::Path) -> Vec<String> {
    let mut z = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut names: Vec<String> = (0..z.len()).map(|i| z.by_index(i).unwrap().name().unwrap().to_string()).collect();
    names.sort();
    names
}

#[test]
fn an_fmu_holds_its_description_library_and_scenario() {
    let tmp = tempfile::tempdir().unwrap();
    let ex = examples().join("brake-step.toml");
    let o = run(&["fmu", ex.to_str().unwrap(), "--out", "brake.fmu"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let f = tmp.path().join("brake.fmu");
    assert_eq!(
        entries(&f),
        ["binaries/linux64/retarder_fmu.so", "modelDescription.xml", "resources/scenario.json"].map(String::from)
    );
    let mut z = zip::ZipArchive::new(std::fs::File::open(&f).unwrap()).unwrap();
    let mut md = String::new();
    z.by_name("modelDescription.xml").unwrap().read_to_string(&mut md).unwrap();
    let mut sc = String::new();
    z.by_name("resources/scenario.json").unwrap().read_to_string(&mut sc).unwrap();
    // The GUID is the library's hash of the scenario it carries.
    assert!(md.contains(&format!("guid=\"{}\"", retarder_fmu::description::guid(&sc))));
    // The outputs the host reads, with their units; the brake's inputs.
    for v in [
        "name=\"retarder_torque_nm\"",
        "name=\"filling\"",
        "name=\"sump_pressure_gauge_pa\"",
        "name=\"current_in_a\"",
        "name=\"rotor_speed_in_rad_s\"",
    ] {
        assert!(md.contains(v), "{v}");
    }
    assert!(md.contains("<Unit name=\"N.m\"><BaseUnit kg=\"1\" m=\"2\" s=\"-2\"/></Unit>"));
    // Written again over its own FMU: fine.
    let again = run(&["fmu", ex.to_str().unwrap(), "--out", "brake.fmu", "--quiet"], tmp.path());
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(again.stdout.is_empty());
}

#[test]
fn refusals_leave_everything_as_it_was() {
    let tmp = tempfile::tempdir().unwrap();
    let vehicle = examples().join("paper-bus-descent.toml");
    let o = run(&["fmu", vehicle.to_str().unwrap(), "--out", "bus.fmu"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("model.level = \"full\""), "{}", stderr(&o));
    std::fs::write(tmp.path().join("mine.fmu"), "my notes").unwrap();
    let valve = examples().join("valve-step.toml");
    let o = run(&["fmu", valve.to_str().unwrap(), "--out", "mine.fmu"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not an FMU written by retarder"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(tmp.path().join("mine.fmu")).unwrap(), "my notes");
    let o = run(&["fmu", valve.to_str().unwrap(), "--out", "valve.zip"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["fmu", valve.to_str().unwrap(), "--set", "vehicle.mass_kg=-1"], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("vehicle.mass_kg"));
    let mut left: Vec<String> =
        std::fs::read_dir(tmp.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    left.sort();
    assert_eq!(left, ["mine.fmu"]);
}
