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
    assert!(has_text(&labels, "f_po = 0 only") && has_text(&labels, "f_po = 1.5 only") && has_text(&labels, "both"));
    assert_no_overlap("compare", &labels);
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
    for (colour, col) in [("#0072B2", 1), ("#E69F00", 2), ("#009E73", 4)] {
        let lines: Vec<usize> = doc
            .descendants()
            .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some(colour))
            .map(|n| n.attribute("points").unwrap().split_whitespace().count())
            .collect();
        let positive = counts.iter().filter(|r| r[col] > 0).count();
        assert!(lines.contains(&positive), "{colour}: polylines of {lines:?} points, {positive} counts > 0");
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
    let places = steps.iter().filter(|st| st["action"] == "place").count();
    let stays = json["start"].as_array().unwrap().len() + places;
    let doc = roxmltree::Document::parse(&trails).unwrap();
    let paths = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke-width") == Some("2"))
        .filter(|n| n.attribute("points").unwrap().split_whitespace().count() > 2)
        .count();
    assert_eq!(paths, stays, "one trail per stay in contact");
    assert_no_overlap("sheet", &texts(&std::fs::read_to_string(pics.join("sheet.svg")).unwrap()));
    // The animation: a frame per step at least (rolls interpolated), the first held longer.
    let file = std::fs::File::open(pics.join("plan.gif")).unwrap();
    let decoder = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(file)).unwrap();
    let frames: Vec<image::Frame> =
        image::AnimationDecoder::into_frames(decoder).collect::<Result<_, _>>().expect("the GIF decodes");
    assert!(frames.len() > steps.len(), "{} frames for {} steps", frames.len(), steps.len());
    assert_eq!(frames[0].buffer().dimensions(), (480, 480));
    let ms = |f: &image::Frame| f.delay().numer_denom_ms().0 / f.delay().numer_denom_ms().1.max(1);
    assert!(ms(&frames[0]) > ms(&frames[1]));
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
