//! The deployment recipes under deploy/: the Kubernetes manifests are parsed and checked for
//! the fields the recipe relies on, and their commands are run here, on a local folder in place
//! of the shared volume (no cluster is available to the tests; scripts/slurm-e2e.sh runs the
//! SLURM recipe on a real one-node cluster).

use std::path::Path;
use yaml_rust2::{Yaml, YamlLoader};

fn manifest(name: &str) -> Yaml {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("deploy/k8s").join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut docs = YamlLoader::load_from_str(&text).unwrap();
    assert_eq!(docs.len(), 1, "{name}: one document");
    docs.remove(0)
}

/// The pod spec's one container and the shared claim it mounts, with the mount path.
fn container(job: &Yaml) -> (&Yaml, String, String) {
    let pod = &job["spec"]["template"]["spec"];
    assert_eq!(pod["restartPolicy"].as_str(), Some("Never"), "retries are the Job's, per index");
    let containers = pod["containers"].as_vec().unwrap();
    assert_eq!(containers.len(), 1);
    let c = &containers[0];
    let mount = &c["volumeMounts"][0];
    let volume = pod["volumes"]
        .as_vec()
        .unwrap()
        .iter()
        .find(|v| v["name"] == mount["name"])
        .expect("the mounted volume is declared");
    let claim = volume["persistentVolumeClaim"]["claimName"].as_str().expect("a claim").to_string();
    (c, claim, mount["mountPath"].as_str().unwrap().to_string())
}

/// The shell command a container runs (`sh -c CMD`).
fn shell(c: &Yaml) -> String {
    let command: Vec<&str> = c["command"].as_vec().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(command, ["sh", "-c"]);
    c["args"][0].as_str().unwrap().to_string()
}

#[test]
fn the_kubernetes_recipe_is_an_indexed_job_and_a_merge_over_one_volume() {
    let pvc = manifest("pvc.yaml");
    assert_eq!(pvc["kind"].as_str(), Some("PersistentVolumeClaim"));
    let modes: Vec<&str> = pvc["spec"]["accessModes"].as_vec().unwrap().iter().map(|m| m.as_str().unwrap()).collect();
    assert!(modes.contains(&"ReadWriteMany"), "pods on several nodes write at once");
    let claim = pvc["metadata"]["name"].as_str().unwrap();

    let generate = manifest("generate-job.yaml");
    assert_eq!((generate["apiVersion"].as_str(), generate["kind"].as_str()), (Some("batch/v1"), Some("Job")));
    let spec = &generate["spec"];
    assert_eq!(spec["completionMode"].as_str(), Some("Indexed"));
    let completions = spec["completions"].as_i64().unwrap();
    assert!((1..=completions).contains(&spec["parallelism"].as_i64().unwrap()));
    assert!(spec["backoffLimitPerIndex"].as_i64().unwrap() >= 1, "a failed index is retried (and resumes)");
    let (c, generate_claim, mount) = container(&generate);
    assert_eq!(generate_claim, claim);
    let run = shell(c);
    assert!(run.contains(&format!("--shard auto/{completions}")), "one shard per index: {run}");
    assert!(run.contains("--resume") && run.contains("$JOB_COMPLETION_INDEX"), "{run}");

    let merge = manifest("merge-job.yaml");
    assert_eq!(merge["kind"].as_str(), Some("Job"));
    let (m, merge_claim, merge_mount) = container(&merge);
    assert_eq!((merge_claim, &merge_mount), (claim.to_string(), &mount));
    let join = shell(m);

    // The two commands, run here with a folder for the volume and a smaller sampling: the
    // merged file must be the unsharded one.
    let dir = tempfile::tempdir().unwrap();
    let work = dir.path().to_str().unwrap();
    std::fs::create_dir_all(dir.path().join("input")).unwrap();
    let gaitmap = env!("CARGO_BIN_EXE_gaitmap");
    let local = |cmd: &str| cmd.replace(&mount, work).replace("exec gaitmap", &format!("exec {gaitmap}"));
    let sample = [gaitmap, "sample", "--shape", "data/part.csv", "--samples", "60", "--radius", "7", "-o"];
    let contacts = format!("{work}/input/contacts.csv");
    assert!(std::process::Command::new(sample[0]).args(&sample[1..]).arg(&contacts).status().unwrap().success());
    for index in 0..completions {
        let status = std::process::Command::new("sh")
            .args(["-c", &local(&run)])
            .env("JOB_COMPLETION_INDEX", index.to_string())
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .status()
            .unwrap();
        assert!(status.success(), "index {index}: {}", local(&run));
    }
    assert!(std::process::Command::new("sh").args(["-c", &local(&join)]).status().unwrap().success());
    let merged = join.split("-o ").nth(1).unwrap().trim().replace(&mount, work);
    let whole = format!("{work}/whole.gmap");
    let unsharded = local(&run)
        .replace(&format!("--shard auto/{completions} --resume "), "")
        .replace(&format!("{work}/parts/part-$JOB_COMPLETION_INDEX.gmap"), &whole);
    assert!(std::process::Command::new("sh").args(["-c", &unsharded]).status().unwrap().success(), "{unsharded}");
    assert_eq!(std::fs::read(&merged).unwrap(), std::fs::read(&whole).unwrap());
}
