//! Pictures are checked as data: the SVG is parsed (its labels, its elements against the map's
//! members, no two text boxes overlapping) and the PNG decoded (its size, and its member pixels
//! against the SVG's member area).

use crate::cli_util::{fails, ok, s};
use resvg::usvg;
use std::collections::BTreeSet;
use std::path::Path;

const MEMBER: &str = "#0072B2";
const ONLY_FIRST: &str = "#E69F00";
const ONLY_SECOND: &str = "#56B4E9";

/// Every text of an SVG with its box in pixels, laid out in the bundled font.
fn texts(svg: &str) -> Vec<(String, usvg::Rect)> {
    let mut db = usvg::fontdb::Database::new();
    db.load_font_data(dejavu::sans::regular().to_vec());
    db.set_sans_serif_family("DejaVu Sans");
    let opt = usvg::Options { fontdb: std::sync::Arc::new(db), ..Default::default() };
    let tree = usvg::Tree::from_str(svg, &opt).expect("the SVG parses");
    let mut out = Vec::new();
    collect(tree.root(), &mut out);
    out
}

fn collect(group: &usvg::Group, out: &mut Vec<(String, usvg::Rect)>) {
    for node in group.children() {
        match node {
            usvg::Node::Group(g) => collect(g, out),
            usvg::Node::Text(t) => {
                let words: String = t.chunks().iter().map(|c| c.text()).collect();
                out.push((words.trim().to_string(), t.abs_bounding_box()));
            }
            _ => {}
        }
    }
}

/// No two labels overlap (by more than a pixel's sliver: neighbouring glyph boxes may touch).
fn assert_no_overlap(what: &str, texts: &[(String, usvg::Rect)]) {
    for (a, (ta, ra)) in texts.iter().enumerate() {
        for (tb, rb) in &texts[a + 1..] {
            let w = ra.right().min(rb.right()) - ra.left().max(rb.left());
            let h = ra.bottom().min(rb.bottom()) - ra.top().max(rb.top());
            assert!(w <= 0.5 || h <= 0.5, "{what}: '{ta}' {ra:?} overlaps '{tb}' {rb:?}");
        }
    }
}

/// Every label lies inside the picture.
fn assert_inside(what: &str, svg: &str, texts: &[(String, usvg::Rect)]) {
    let doc = roxmltree::Document::parse(svg).unwrap();
    let size = |a| doc.root_element().attribute(a).unwrap().parse::<f32>().unwrap();
    let (w, h) = (size("width"), size("height"));
    for (t, r) in texts {
        assert!(
            r.left() >= 0.0 && r.top() >= 0.0 && r.right() <= w && r.bottom() <= h,
            "{what}: '{t}' {r:?} leaves {w}×{h}"
        );
    }
}

fn has_text(texts: &[(String, usvg::Rect)], needle: &str) -> bool {
    texts.iter().any(|(t, _)| t.contains(needle))
}

/// Rectangles filled with `colour`: (x, y, width, height).
fn rects(svg: &str, colour: &str) -> Vec<[f64; 4]> {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("rect") && n.attribute("fill") == Some(colour))
        .map(|n| ["x", "y", "width", "height"].map(|a| n.attribute(a).unwrap().parse().unwrap()))
        .collect()
}

/// A command line's words (paths here have no spaces).
fn words(line: &str) -> Vec<&str> {
    line.split(' ').collect()
}

/// The pairs of `gaitmap list`.
fn pairs(gmap: &Path) -> BTreeSet<(usize, usize)> {
    ok(&["list", s(gmap), "--map", "M2"])
        .lines()
        .map(|l| {
            let v: Vec<usize> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            (v[0], v[1])
        })
        .collect()
}

/// Runs of consecutive members along each row j of the N × N picture.
fn row_runs(n: usize, member: impl Fn(usize, usize) -> bool) -> usize {
    (0..n).map(|j| (0..n).filter(|&i| member(i, j) && (i == 0 || !member(i - 1, j))).count()).sum()
}

fn part(dir: &Path, name: &str, adhesion: &str) -> std::path::PathBuf {
    let gmap = dir.join(name);
    let args = ["--samples", "90", "--fingers", "3", "--mu", "0.3", "--radius", "7", "--adhesion", adhesion];
    let mut all = vec!["generate", "--shape", "data/part.csv", "-o", s(&gmap)];
    all.extend(args);
    ok(&all);
    gmap
}

#[test]
fn map_pictures_draw_the_members_and_their_labels() {
    let dir = tempfile::tempdir().unwrap();
    let (dry, sticky) = (part(dir.path(), "dry.gmap", "0"), part(dir.path(), "sticky.gmap", "1.5"));
    let (svg, png) = (dir.path().join("m2.svg"), dir.path().join("m2.png"));
    ok(&["render", s(&dry), "--map", "M2", "-o", s(&svg), "-o", s(&png)]);
    let text = std::fs::read_to_string(&svg).unwrap();
    let labels = texts(&text);
    assert!(has_text(&labels, "M2: N = 90") && has_text(&labels, "µ = 0.3, f_po = 0"), "{labels:?}");
    assert!(has_text(&labels, "finger 1: arc length s") && has_text(&labels, "finger 2: arc length s"));
    assert!(has_text(&labels, "unreachable"), "the part's slot is unreachable: {labels:?}");
    assert_no_overlap("M2", &labels);
    assert_inside("M2", &text, &labels);
    // One rectangle per run of members along a row, and one legend swatch.
    let members = pairs(&dry);
    assert!(!members.is_empty());
    let member = |i: usize, j: usize| members.contains(&(i.min(j), i.max(j))) && i != j;
    let cells = rects(&text, MEMBER);
    assert_eq!(cells.len(), row_runs(90, member) + 1);
    // The PNG is the SVG at twice the size: its member-coloured area is the rectangles' area.
    let img = image::open(&png).unwrap().into_rgb8();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let width: u32 = doc.root_element().attribute("width").unwrap().parse().unwrap();
    assert_eq!(img.width(), 2 * width);
    let area: f64 = cells.iter().map(|r| r[2] * r[3]).sum::<f64>() * 4.0;
    let blue = img.pixels().filter(|p| p.0 == [0, 114, 178]).count() as f64;
    assert!((blue - area).abs() < 0.05 * area, "{blue} member pixels for an area of {area}");

    // Overlaid: the dry members lie inside the sticky ones (adhesion only adds), so no cell is
    // dry-only, and the sticky-only and both cells are the sticky map's.
    let cmp = dir.path().join("cmp.svg");
    ok(&["render", s(&dry), "--map", "M2", "--compare", s(&sticky), "-o", s(&cmp)]);
    let text = std::fs::read_to_string(&cmp).unwrap();
    let labels = texts(&text);
    assert!(has_text(&labels, "f_po = 1.5 only") && has_text(&labels, "both"), "{labels:?}");
    assert_no_overlap("compare", &labels);
    assert!(has_text(&labels, "f_po = 0 only (none)"), "a class without cells says so: {labels:?}");
    let wet = pairs(&sticky);
    assert!(members.is_subset(&wet) && wet.len() > members.len());
    let in_wet = |i: usize, j: usize| wet.contains(&(i.min(j), i.max(j))) && i != j;
    assert_eq!(rects(&text, ONLY_FIRST).len(), 1, "only the legend swatch");
    assert_eq!(rects(&text, MEMBER).len(), row_runs(90, member) + 1);
    assert_eq!(rects(&text, ONLY_SECOND).len(), row_runs(90, |i, j| in_wet(i, j) && !member(i, j)) + 1);

    // Slices name their fixed finger; maps of other contacts cannot be overlaid.
    let d3 = dir.path().join("d3.svg");
    ok(&["render", s(&sticky), "--map", "D3", "--removed", "20", "-o", s(&d3)]);
    let labels = texts(&std::fs::read_to_string(&d3).unwrap());
    assert!(has_text(&labels, "lifted finger at contact 20"), "{labels:?}");
    assert_no_overlap("D3", &labels);
    let m3 = dir.path().join("m3.svg");
    ok(&["render", s(&dry), "--map", "M3", "--fixed", "40", "-o", s(&m3)]);
    let text = std::fs::read_to_string(&m3).unwrap();
    let labels = texts(&text);
    assert!(has_text(&labels, "M3 with finger 3 at 40") && has_text(&labels, "finger 3 at contact 40"), "{labels:?}");
    assert_no_overlap("M3", &labels);
    let triples: BTreeSet<[usize; 3]> = ok(&["list", s(&dry), "--map", "M3"])
        .lines()
        .map(|l| {
            let v: Vec<usize> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2]]
        })
        .collect();
    let with_40 = |i: usize, j: usize| {
        let mut t = [i, j, 40];
        t.sort_unstable();
        i != j && i != 40 && j != 40 && triples.contains(&t)
    };
    assert_eq!(rects(&text, MEMBER).len(), row_runs(90, with_40) + 1);
    // Maps of the same physics are told apart by file name, and the physics go in the title.
    let twin = dir.path().join("twin");
    std::fs::create_dir(&twin).unwrap();
    std::fs::copy(&dry, twin.join("dry.gmap")).unwrap();
    ok(&["render", s(&dry), "--map", "M2", "--compare", s(&twin.join("dry.gmap")), "-o", s(&cmp)]);
    let labels = texts(&std::fs::read_to_string(&cmp).unwrap());
    assert!(has_text(&labels, "µ = 0.3, f_po = 0") && has_text(&labels, "twin/dry.gmap only (none)"), "{labels:?}");
    fails(
        &["render", s(&dry), "--map", "D3", "--removed", "3", "--compare", s(&wet_two(dir.path())), "-o", s(&cmp)],
        &["D3"],
    );
    let other = dir.path().join("other.gmap");
    ok(&words(&format!(
        "generate --shape ellipse:40,30 --samples 90 --fingers 2 --mu 0.3 --radius 7 -o {}",
        s(&other)
    )));
    fails(
        &["render", s(&dry), "--map", "M2", "--compare", s(&other), "-o", s(&cmp)],
        &["--compare", "contacts differ"],
    );
    fails(&["render", s(&dry), "--map", "M2", "-o", s(&dir.path().join("m2.jpg"))], &["--output", ".svg or .png"]);
}

/// A two-finger map of the same contacts as `part`'s: it has no D3.
fn wet_two(dir: &Path) -> std::path::PathBuf {
    let gmap = dir.join("two.gmap");
    let cmd = format!("generate --shape data/part.csv --samples 90 --fingers 2 --mu 0.3 --radius 7 -o {}", s(&gmap));
    ok(&words(&cmd));
    gmap
}

#[test]
fn big_maps_are_drawn_in_blocks() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = dir.path().join("big.gmap");
    let cmd = format!("generate --shape ellipse:60,40 --samples 700 --fingers 2 --mu 0.4 --radius 3 -o {}", s(&gmap));
    ok(&words(&cmd));
    let svg = dir.path().join("big.svg");
    ok(&["render", s(&gmap), "--map", "M2", "-o", s(&svg)]);
    let text = std::fs::read_to_string(&svg).unwrap();
    let labels = texts(&text);
    assert!(has_text(&labels, "cell: 2×2 contacts"), "{labels:?}");
    assert_no_overlap("big", &labels);
    // A cell is a member when any pair of its 2 × 2 block is.
    let members = pairs(&gmap);
    let block = |i: usize, j: usize| {
        (2 * i..2 * i + 2).any(|a| (2 * j..2 * j + 2).any(|b| a != b && members.contains(&(a.min(b), a.max(b)))))
    };
    assert_eq!(rects(&text, MEMBER).len(), row_runs(350, block) + 1);
}

#[test]
fn sweep_charts_draw_one_line_per_map() {
    let dir = tempfile::tempdir().unwrap();
    let (svg, png) = (dir.path().join("s.svg"), dir.path().join("s.png"));
    let csv = dir.path().join("s.csv");
    let mut args = vec!["sweep", "--shape", "ellipse:40,25", "--samples", "48", "--radius", "5", "--fingers", "3"];
    args.extend(["--mu", "0.1:1.5:5", "-o", s(&csv), "--plot", s(&svg), "--plot", s(&png), "--log"]);
    ok(&args);
    let text = std::fs::read_to_string(&svg).unwrap();
    let labels = texts(&text);
    for needle in ["M2", "M3", "D3", "friction coefficient µ", "count (log scale)", "N = 48"] {
        assert!(has_text(&labels, needle), "no '{needle}' in {labels:?}");
    }
    assert_no_overlap("sweep", &labels);
    // Each map's line has one point per µ (a count of 0 would break it on the log axis).
    let counts: Vec<Vec<u64>> = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').skip(2).map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(counts.len(), 5);
    let doc = roxmltree::Document::parse(&text).unwrap();
    let mut right = 0.0f32;
    for (colour, col) in [("#0072B2", 1), ("#E69F00", 2), ("#009E73", 4)] {
        // The data line: the polyline of more than the legend swatch's two points.
        let lines: Vec<Vec<f32>> = doc
            .descendants()
            .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some(colour))
            .map(|n| {
                n.attribute("points")
                    .unwrap()
                    .split_whitespace()
                    .map(|p| p.split(',').next().unwrap().parse().unwrap())
                    .collect()
            })
            .filter(|xs: &Vec<f32>| xs.len() > 2)
            .collect();
        let positive = counts.iter().filter(|r| r[col] > 0).count();
        assert_eq!(lines.len(), 1, "{colour}: one data line");
        assert_eq!(lines[0].len(), positive, "{colour}: a point per count > 0");
        right = right.max(lines[0].iter().cloned().fold(0.0, f32::max));
    }
    // The legend lies beside the data, not on it.
    for name in ["M2", "M3", "D3"] {
        let (_, r) = labels.iter().find(|(t, _)| t == name).unwrap();
        assert!(r.left() > right, "legend '{name}' at {r:?}, data up to x = {right}");
    }
    let img = image::open(&png).unwrap().into_rgb8();
    assert!(img.pixels().any(|p| p.0 == [230, 159, 0]), "the M3 line is drawn");
}

#[test]
fn plan_pictures_trails_and_animation() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part(dir.path(), "p.gmap", "0");
    let plan = dir.path().join("plan.json");
    let pics = dir.path().join("pics");
    ok(&["plan", s(&gmap), "--rotate", "400", "-o", s(&plan), "--render", s(&pics)]);
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let steps = json["steps"].as_array().unwrap();
    for name in ["start", "sheet", "trails"] {
        for ext in ["svg", "png"] {
            assert!(pics.join(format!("{name}.{ext}")).exists(), "{name}.{ext}");
        }
    }
    // The trails: one path per stay of a finger in contact, each finger in the legend.
    let trails = std::fs::read_to_string(pics.join("trails.svg")).unwrap();
    let labels = texts(&trails);
    assert_no_overlap("trails", &labels);
    let fingers = json["fingers"].as_u64().unwrap() as usize;
    for f in 1..=fingers {
        assert!(has_text(&labels, &format!("finger {f}")));
    }
    // Per finger, the stays in contact that roll: the start, then every place.
    let mut touching: Vec<Option<u64>> = vec![None; fingers + 1];
    for c in json["start"].as_array().unwrap() {
        touching[c["finger"].as_u64().unwrap() as usize] = Some(c["index"].as_u64().unwrap());
    }
    let mut rolled = vec![false; fingers + 1];
    let mut stays = vec![0; fingers + 1];
    for st in steps {
        let now: Vec<(usize, u64)> = st["contacts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| (c["finger"].as_u64().unwrap() as usize, c["index"].as_u64().unwrap()))
            .collect();
        for f in 1..=fingers {
            let next = now.iter().find(|c| c.0 == f).map(|c| c.1);
            if touching[f].is_some() && next.is_some() && st["action"] == "roll" {
                rolled[f] = true;
            }
            if touching[f].is_some() && next.is_none() && std::mem::take(&mut rolled[f]) {
                stays[f] += 1;
            }
            touching[f] = next;
        }
    }
    let doc = roxmltree::Document::parse(&trails).unwrap();
    for f in 1..=fingers {
        let ends = usize::from(touching[f].is_some() && rolled[f]);
        let colour = ["#0072B2", "#E69F00", "#009E73"][f - 1];
        let paths = doc
            .descendants()
            .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some(colour))
            .filter(|n| n.attribute("points").unwrap().split_whitespace().count() > 2)
            .count();
        assert_eq!(paths, stays[f] + ends, "finger {f}: one trail per stay in contact that rolls");
    }
    assert_no_overlap("sheet", &texts(&std::fs::read_to_string(pics.join("sheet.svg")).unwrap()));
    // The animation: a frame per step at least (rolls interpolated), the first held longer.
    let frames = gif_frames(&pics.join("plan.gif"));
    // A short plan: every roll in four poses (three between contacts, then the rolled state).
    let rolls = steps.iter().filter(|st| st["action"] == "roll").count();
    assert!(1 + steps.len() + 3 * rolls <= 480 && rolls <= 375, "the plan is short");
    assert_eq!(frames.len(), 1 + steps.len() + 3 * rolls, "{} frames for {} steps", frames.len(), steps.len());
    assert_eq!(frames[0].buffer().dimensions(), (480, 480));
    let ms = |f: &image::Frame| f.delay().numer_denom_ms().0 / f.delay().numer_denom_ms().1.max(1);
    assert!(ms(&frames[0]) > ms(&frames[1]));
}

/// The GIF's frames.
fn gif_frames(path: &Path) -> Vec<image::Frame> {
    let file = std::fs::File::open(path).unwrap();
    let decoder = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(file)).unwrap();
    image::AnimationDecoder::into_frames(decoder).collect::<Result<_, _>>().expect("the GIF decodes")
}

#[test]
fn long_plans_give_a_film_of_bounded_length() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part(dir.path(), "p.gmap", "0");
    let (plan, pics) = (dir.path().join("plan.json"), dir.path().join("pics"));
    ok(&["plan", s(&gmap), "--rotate", "14000", "--weight", "3", "-o", s(&plan), "--render", s(&pics)]);
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let steps = json["steps"].as_array().unwrap().len();
    let frames = gif_frames(&pics.join("plan.gif"));
    let seconds: f64 = frames
        .iter()
        .map(|f| f64::from(f.delay().numer_denom_ms().0) / f64::from(f.delay().numer_denom_ms().1))
        .sum::<f64>()
        / 1000.0;
    assert!(steps > 480 && frames.len() <= 480, "{} frames for {steps} steps", frames.len());
    // 30 s of rolls, 30 s of places and removes, and the start and the end.
    assert!((10.0..=63.0).contains(&seconds), "{seconds} s");
    // Every step file sorts in step order.
    let mut names: Vec<String> = std::fs::read_dir(&pics)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.starts_with("step-") && n.ends_with(".svg"))
        .collect();
    names.sort();
    let numbers: Vec<usize> = names.iter().map(|n| n[5..n.len() - 4].parse().unwrap()).collect();
    assert!(numbers.windows(2).all(|w| w[0] < w[1]), "{names:?}");
}

#[test]
fn surface_pictures_draw_every_contact() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = dir.path().join("e.gmap");
    ok(&words(&format!(
        "generate --shape ellipsoid:10,7,5 --samples 40 --fingers 2 --mu 0.5 --radius 1 -o {}",
        s(&gmap)
    )));
    let svg = dir.path().join("e.svg");
    ok(&["render", s(&gmap), "--surface", "--grasp", "3,17", "-o", s(&svg)]);
    let text = std::fs::read_to_string(&svg).unwrap();
    let labels = texts(&text);
    assert!(has_text(&labels, "N = 40") && has_text(&labels, "17"), "{labels:?}");
    assert_no_overlap("surface", &labels);
    let doc = roxmltree::Document::parse(&text).unwrap();
    let filled = doc.descendants().filter(|n| n.has_tag_name("circle") && n.attribute("fill") != Some("none")).count();
    // Every contact, the grasp's two contacts again in red, and no more.
    assert_eq!(filled, 40 + 2);
}
