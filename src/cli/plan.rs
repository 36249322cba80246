//! `gaitmap plan` and `gaitmap validate-plan`.

use gaitmap::model::ContactSet;
use gaitmap::model::{domain, AdhesionModel, Params, Problem};
use gaitmap::plan::{
    self, format_deg, Action, FileMaps, Kinematics, MapSource, Objective, OnDemandMaps, Plan, PlanRequest,
    SearchProgress,
};
use gaitmap::store::{MapFile, Output, OutputDir};
use gaitmap::{Error, Result};
use indicatif::{HumanBytes, ProgressBar, ProgressStyle};
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub(crate) struct Args {
    /// Map file to plan over (omit with --on-demand).
    #[arg(conflicts_with = "on_demand")]
    file: Option<PathBuf>,
    /// Rotation to achieve, degrees (negative: clockwise; beyond the goal tolerance of 1e-9 rad,
    /// at most ±36000).
    #[arg(long, allow_negative_numbers = true)]
    rotate: f64,
    /// Initial grasp: contact indices of fingers 1, 2[, 3]; omitted, the planner picks the best.
    #[arg(long, value_delimiter = ',')]
    start: Option<Vec<u32>>,
    /// Number of fingers F (default: the map file's K).
    #[arg(long)]
    fingers: Option<usize>,
    /// Candidate starts for the multi-source search: this many grasps that roll furthest, and as
    /// many from distinct strips (0 = every grasp).
    #[arg(long, default_value_t = 64)]
    seeds: usize,
    /// What an optimal plan minimises: the distance the fingers travel, or the number of
    /// re-grasps first and then the distance.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Distance)]
    objective: ObjectiveArg,
    /// Heuristic weight ≥ 1 (1: optimal plans; e.g. 1.5: faster, at most 1.5× costlier).
    #[arg(long, default_value_t = 1.0)]
    weight: f64,
    /// Give up after this many search expansions.
    #[arg(long, default_value_t = 3_000_000)]
    max_expansions: usize,
    /// Give up before the search holds more memory than this: bytes, or a number with K, M, G
    /// or T (powers of 1024), e.g. 500M, 2G.
    #[arg(long, default_value = "4G", value_parser = parse_size)]
    max_memory: usize,
    /// Print the plan as JSON.
    #[arg(long)]
    json: bool,
    /// Also write the JSON plan here (`-`: standard output).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Draw the plan into this folder: every key step, a contact sheet of them and the
    /// finger-centre trails (each as SVG and PNG), and plan.gif, an animation of every step.
    #[arg(long)]
    render: Option<PathBuf>,
    /// Evaluate each tuple the search touches with the CPU kernel instead of reading a file.
    #[arg(long)]
    on_demand: bool,
    #[command(flatten)]
    source: super::source::ContactSource,
    /// On demand: friction coefficient.
    #[arg(long)]
    mu: Option<f64>,
    /// On demand: pull-off force.
    #[arg(long, default_value_t = 0.0)]
    adhesion: f64,
    /// On demand: exact or eq7.
    #[arg(long, default_value = "exact")]
    adhesion_model: String,
    /// On demand: finger radius.
    #[arg(long)]
    radius: Option<f64>,
    /// Skip the map checksums.
    #[arg(long)]
    no_verify: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ObjectiveArg {
    Distance,
    Regrasps,
}

pub(crate) fn run(a: Args) -> Result<()> {
    let mut inputs = a.source.inputs();
    inputs.extend(a.file.as_deref());
    super::check_stdout(&inputs)?;
    let output = a.output.as_deref().map(|p| super::output(p, &inputs)).transpose()?;
    // The picture folder is written as a whole and checked before the search: it must not
    // hold an input or the JSON plan.
    let mut keep = inputs.clone();
    keep.extend(a.output.as_deref());
    let render = a
        .render
        .as_deref()
        .map(|d| {
            super::folder(d)?;
            OutputDir::new(d, &keep, super::forced(), |name| [".png", ".svg", ".gif"].iter().any(|e| name.ends_with(e)))
        })
        .transpose()?;
    if !a.on_demand && a.source.given() {
        return Err(Error::param("--contacts/--shape", "need --on-demand (a map file embeds its own contacts)"));
    }
    if !a.on_demand && (a.mu.is_some() || a.radius.is_some() || a.adhesion != 0.0 || a.adhesion_model != "exact") {
        return Err(Error::param(
            "--mu/--radius/--adhesion/--adhesion-model",
            "need --on-demand (a map file was made with its own; see `gaitmap stats`)",
        ));
    }
    let (plan, contacts, kin, extra) = if a.on_demand {
        let mu = a.mu.ok_or_else(|| Error::param("--mu", "required with --on-demand"))?;
        let radius = a.radius.ok_or_else(|| Error::param("--radius", "required with --on-demand"))?;
        let params = Params {
            mu,
            pull_off: a.adhesion,
            adhesion_model: a.adhesion_model.parse::<AdhesionModel>()?,
            wext: [0.0; 3],
            radius,
        };
        params.validate()?;
        // Loading checks the contacts against the input domain; the parameters need its L.
        let (contacts, _) = a.source.load_planar(radius, "the planner")?;
        let problem = Problem::new(&contacts, params);
        domain::check_params(&params, problem.torque_scale)?;
        let fingers = a.fingers.unwrap_or(3);
        let maps = OnDemandMaps::new(&problem, fingers, Some(&super::INTERRUPTED))?;
        let kin = Kinematics::with_frame(&contacts, radius, problem.origin, problem.torque_scale);
        let plan = searching(&a, |report| plan::plan(&kin, &maps, &request(&a, fingers, report)))?;
        let words = maps.words_computed();
        (plan, contacts, kin, format!("{words} map words computed on demand"))
    } else {
        let path = a
            .file
            .as_ref()
            .ok_or_else(|| Error::param("FILE", "give a map file, or --on-demand with a contact set"))?;
        let file = MapFile::open(path, !a.no_verify)?;
        let meta = file.meta();
        let kin = Kinematics::of_map(meta)?;
        let maps = FileMaps::new(&file)?;
        let fingers = a.fingers.unwrap_or(meta.fingers);
        let plan = searching(&a, |report| plan::plan(&kin, &maps, &request(&a, fingers, report)))?;
        (plan, meta.planar("the planner")?.contacts.to_set(), kin, String::new())
    };
    warn_overshoot(&plan);
    let json = serde_json::to_string_pretty(&plan).expect("serialises");
    // Files first, so that a closed or full stdout leaves them complete.
    let to_stdout = output.as_ref().is_some_and(Output::is_stdout);
    if let Some(out) = output.as_ref().filter(|_| !to_stdout) {
        super::write(out, json.as_bytes())?;
    }
    if let Some(dir) = render {
        super::with_cleanup(|| write_pictures(&dir, &contacts, &kin, &plan))?;
    }
    // `-o -` is the JSON on stdout, once, as --json prints it.
    if a.json || to_stdout {
        super::print(&format!("{json}\n"))
    } else {
        let mut text = Vec::new();
        print_plan(&mut text, &plan).expect("writing to memory does not fail");
        if !extra.is_empty() {
            text.extend_from_slice(format!("{extra}\n").as_bytes());
        }
        super::print(&String::from_utf8(text).expect("the plan text is UTF-8"))
    }
}

/// A plan that turns far past the rotation asked for is valid but likely not what was meant:
/// its steps are too coarse. Say so, with the largest turn of one step.
fn warn_overshoot(plan: &Plan) {
    let over = (plan.achieved_deg - plan.rotate_deg).abs();
    if over > 1.0 && over > 0.1 * plan.rotate_deg.abs() {
        let thetas: Vec<f64> = std::iter::once(0.0).chain(plan.steps.iter().map(|s| s.theta_deg)).collect();
        let largest = thetas.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max);
        note!(
            "gaitmap: warning: the plan turns {}° for the {}° asked: one step turns the object by up to {}°; \
             sample the contour more finely for finer rotations",
            format_deg(plan.achieved_deg),
            format_deg(plan.rotate_deg),
            format_deg(largest)
        );
    }
}

/// The plan's pictures, into the folder `dir` as a whole.
fn write_pictures(dir: &OutputDir, contacts: &ContactSet, kin: &Kinematics, plan: &Plan) -> Result<()> {
    use gaitmap::render::{Figure, Format, PlanPictures};
    let pictures = PlanPictures::new(contacts, kin, plan);
    let (keys, of) = pictures.key_steps();
    let dir = dir.begin()?;
    let save = |name: &str, figure: &Figure| -> Result<()> {
        for (format, ext) in [(Format::Svg, "svg"), (Format::Png, "png")] {
            super::check_interrupt()?;
            let file = format!("{name}.{ext}");
            std::fs::write(dir.file(&file), figure.encode(format)?).map_err(|e| Error::io(dir.final_path(&file), e))?;
        }
        Ok(())
    };
    for (name, k) in &keys {
        save(name, &pictures.frame(*k)?)?;
    }
    let ks: Vec<usize> = keys.iter().map(|k| k.1).collect();
    save("sheet", &pictures.sheet(&ks)?)?;
    save("trails", &pictures.trails()?)?;
    // Encoded in memory (3.6 MB for a 36000° plan's 480 frames), so that a failed write
    // cannot go unnoticed.
    let mut gif = Vec::new();
    let frames = pictures.animation(&mut gif, &super::check_interrupt)?;
    std::fs::write(dir.file("plan.gif"), gif).map_err(|e| Error::io(dir.final_path("plan.gif"), e))?;
    let shown = dir.final_path("");
    dir.publish()?;
    let of = if of > keys.len() { format!(" (of {of} key steps, evenly spaced)") } else { String::new() };
    note!(
        "wrote {} key-step picture{}{of}, sheet and trails (.svg and .png) and plan.gif ({frames} frame{}) to {}",
        keys.len(),
        if keys.len() == 1 { "" } else { "s" },
        if frames == 1 { "" } else { "s" },
        shown.display()
    );
    Ok(())
}

/// Run `search` with a spinner on stderr that shows where a long search stands (drawn only on
/// a terminal, like `generate`'s bar).
fn searching(a: &Args, search: impl FnOnce(&dyn Fn(&SearchProgress)) -> Result<Plan>) -> Result<Plan> {
    let bar = ProgressBar::new_spinner();
    bar.set_style(ProgressStyle::with_template("{spinner} {msg} ({elapsed})").expect("valid template"));
    let goal = format_deg(a.rotate.abs());
    let report = |p: &SearchProgress| {
        bar.set_message(format!(
            "planning: {} expansions, {} states, {}, turned {}° of {goal}°, f = {:.2}",
            p.expansions,
            p.states,
            HumanBytes(p.memory_bytes as u64),
            format_deg(p.turned_deg),
            p.f
        ))
    };
    let plan = search(&report);
    bar.finish_and_clear();
    plan
}

/// Largest plan file `validate-plan` reads (a plan of millions of steps).
const MAX_PLAN_BYTES: u64 = 1 << 30;

fn request<'a>(a: &Args, fingers: usize, progress: &'a dyn Fn(&SearchProgress)) -> PlanRequest<'a> {
    PlanRequest {
        rotate_deg: a.rotate,
        fingers,
        start: a.start.clone(),
        seeds: a.seeds,
        heuristic: true,
        max_expansions: a.max_expansions,
        max_memory: a.max_memory,
        weight: a.weight,
        objective: match a.objective {
            ObjectiveArg::Distance => Objective::Distance,
            ObjectiveArg::Regrasps => Objective::Regrasps,
        },
        interrupt: Some(&super::INTERRUPTED),
        progress: Some(progress),
    }
}

/// A size in bytes: "1000000", "500M", "2G", "1.5GiB" (K, M, G, T are powers of 1024).
fn parse_size(text: &str) -> std::result::Result<usize, String> {
    let bad = || format!("'{text}' is not a size (give bytes, or e.g. 500M, 2G)");
    let t = text.trim();
    let t = t.strip_suffix("iB").or_else(|| t.strip_suffix('B')).unwrap_or(t);
    let (number, unit) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => {
            let shift = match c.to_ascii_uppercase() {
                'K' => 10,
                'M' => 20,
                'G' => 30,
                'T' => 40,
                _ => return Err(bad()),
            };
            (&t[..i], (1u64 << shift) as f64)
        }
        _ => (t, 1.0),
    };
    let bytes = number.trim().parse::<f64>().map_err(|_| bad())? * unit;
    if !(bytes >= 1.0 && bytes < usize::MAX as f64) {
        return Err(format!("'{text}' must be at least 1 byte and fit this machine's address space"));
    }
    Ok(bytes as usize)
}

/// `x` with `decimals` decimals, never "-0.00".
fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    match s.strip_prefix('-') {
        Some(magnitude) if magnitude.bytes().all(|b| b == b'0' || b == b'.') => magnitude.to_string(),
        _ => s,
    }
}

fn print_plan(out: &mut dyn Write, p: &Plan) -> std::io::Result<()> {
    let start: Vec<String> = p.start.iter().map(|c| format!("finger {} at {}", c.finger, c.index)).collect();
    writeln!(
        out,
        "rotate {}° (reached {}°) over N = {} with {} fingers; start: {}",
        format_deg(p.rotate_deg),
        fixed(p.achieved_deg, 2),
        p.n,
        p.fingers,
        start.join(", ")
    )?;
    let mut k = 0;
    while k < p.steps.len() {
        let st = &p.steps[k];
        if st.action == Action::Roll {
            let mut end = k;
            while end + 1 < p.steps.len() && p.steps[end + 1].action == Action::Roll {
                end += 1;
            }
            let cost: f64 = p.steps[k..=end].iter().map(|s| s.cost).sum();
            let slip = p.steps[k..=end].iter().filter_map(|s| s.slip_deg).fold(0.0, f64::max);
            let at: Vec<String> = p.steps[end].contacts.iter().map(|c| format!("{}@{}", c.finger, c.index)).collect();
            writeln!(
                out,
                "  roll ×{:<3} to θ = {:>8}°  cost {:>8}  max slip {}°  [{}]",
                end - k + 1,
                fixed(p.steps[end].theta_deg, 2),
                fixed(cost, 2),
                fixed(slip, 3),
                at.join(" ")
            )?;
            k = end + 1;
        } else {
            let at: Vec<String> = st.contacts.iter().map(|c| format!("{}@{}", c.finger, c.index)).collect();
            writeln!(
                out,
                "  {:<6} finger {}   θ = {:>8}°  cost {:>8}  [{}]",
                st.action,
                st.finger.unwrap_or(0),
                fixed(st.theta_deg, 2),
                fixed(st.cost, 2),
                at.join(" ")
            )?;
            k += 1;
        }
    }
    writeln!(out, "totals: {} re-grasps, {} rolls, cost {}", p.totals.regrasps, p.totals.rolls, fixed(p.totals.cost, 2))
}

#[derive(clap::Args)]
pub(crate) struct ValidateArgs {
    /// The plan (JSON from `gaitmap plan -o`).
    plan: PathBuf,
    /// The map file to check it against.
    file: PathBuf,
    /// Skip the map checksums.
    #[arg(long)]
    no_verify: bool,
}

pub(crate) fn validate(a: ValidateArgs) -> Result<()> {
    super::check_stdout(&[&a.plan, &a.file])?;
    let text = gaitmap::model::textfile::read(&a.plan, MAX_PLAN_BYTES, MAX_PLAN_BYTES as usize)?;
    let plan: Plan = serde_json::from_str(&text).map_err(|e| Error::Parse {
        path: a.plan.clone(),
        line: e.line(),
        msg: format!("not a gaitmap plan: {e}"),
    })?;
    let file = MapFile::open(&a.file, !a.no_verify)?;
    let meta = file.meta();
    let kin = Kinematics::of_map(meta)?;
    let maps = FileMaps::new(&file)?;
    let errs = plan::validate(&plan, &kin, &maps as &dyn MapSource);
    if errs.is_empty() {
        super::print(&format!(
            "valid: {} steps, {} re-grasps, {}° against {}\n",
            plan.steps.len(),
            plan.totals.regrasps,
            fixed(plan.achieved_deg, 2),
            a.file.display()
        ))
    } else {
        for e in &errs {
            note!("  {e}");
        }
        Err(Error::Input {
            path: a.plan.clone(),
            msg: format!("invalid against {}: {} problem(s), first: {}", a.file.display(), errs.len(), errs[0]),
        })
    }
}
