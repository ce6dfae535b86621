//! The self-contained view page.

use base64::Engine;
use dynamics::Robot;
use serde::Serialize;

use crate::frames::PlanFrames;

/// Default cap on the frames embedded in the page: enough for smooth scrubbing and plots,
/// small enough (about 100 kB of JSON) to keep the page light.
pub const DEFAULT_MAX_FRAMES: usize = 400;

const THREE: &str = include_str!("../assets/three.module.min.js");
const ORBIT_CONTROLS: &str = include_str!("../assets/OrbitControls.js");
const THREE_LICENSE: &str = include_str!("../assets/three-LICENSE");
const THREE_VERSION: &str = include_str!("../assets/three-VERSION");
const TEMPLATE: &str = include_str!("../assets/view.html");
const VIEW_JS: &str = include_str!("../assets/view.js");

/// What the page shows besides the plan.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewOptions {
    /// Title (e.g. the plan directory).
    pub title: String,
    /// The force limit `f_max`, N: legs are coloured by `|f_i| / f_max`.
    pub f_max: f64,
    /// Leg-length limits `[l_min, l_max]` (whole leg) to draw in the length plot, if known.
    pub length_limits: Option<[f64; 2]>,
    /// At most this many frames are embedded (see [`PlanFrames::decimate`]).
    pub max_frames: usize,
}

#[derive(Serialize)]
struct PageData<'a> {
    title: &'a str,
    f_max: f64,
    length_limits: Option<[f64; 2]>,
    samples_total: usize,
    base_points: Vec<[f64; 3]>,
    platform_points: Vec<[f64; 3]>,
    upper_lengths: Vec<f64>,
    t: Vec<f64>,
    pose: Vec<[f64; 6]>,
    lengths: Vec<[f64; 6]>,
    forces: Vec<[f64; 6]>,
}

/// Six significant digits: the page draws, it does not compute with these.
fn round(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(5 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

fn round_all<const N: usize>(rows: &[[f64; N]]) -> Vec<[f64; N]> {
    rows.iter().map(|r| r.map(round)).collect()
}

fn data_url(js: &str) -> String {
    format!(
        "data:text/javascript;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(js)
    )
}

/// The view page: one HTML file that needs no server and no network (three.js and the plan
/// are inside it). `frames` is decimated to at most `opts.max_frames` rows.
///
/// The page exposes `window.stewartView` for scripted checks: `platformPosition()` (the
/// drawn platform's position, m), `time()`, `setTime(t)`, `duration`, `frames`,
/// `renderCount()` and `litPixels()` (pixels of the 3D canvas that differ from the
/// background).
pub fn html(robot: &Robot, frames: &PlanFrames, opts: &ViewOptions) -> String {
    let f = frames.decimate(opts.max_frames);
    let data = PageData {
        title: &opts.title,
        f_max: opts.f_max,
        length_limits: opts.length_limits,
        samples_total: frames.len(),
        base_points: robot
            .base_points()
            .iter()
            .map(|v| [v.x, v.y, v.z])
            .collect(),
        platform_points: robot
            .platform_points()
            .iter()
            .map(|v| [v.x, v.y, v.z])
            .collect(),
        upper_lengths: robot.legs().iter().map(|l| l.upper_length).collect(),
        t: f.t.iter().copied().map(round).collect(),
        pose: round_all(&f.pose),
        lengths: round_all(&f.lengths),
        forces: round_all(&f.forces),
    };
    // `<` only occurs inside JSON strings, where `\u003c` means the same: the data cannot
    // close its <script> element.
    let json = serde_json::to_string(&data)
        .expect("plain data serialises")
        .replace('<', "\\u003c");
    let import_map = serde_json::json!({
        "imports": {
            "three": data_url(THREE),
            "three/addons/controls/OrbitControls.js": data_url(ORBIT_CONTROLS),
        }
    });
    let title = opts
        .title
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    TEMPLATE
        .replace("{{TITLE}}", &title)
        .replace("{{THREE_VERSION}}", THREE_VERSION.trim())
        .replace("{{THREE_LICENSE}}", &THREE_LICENSE.replace("--", "- -"))
        .replace("{{IMPORT_MAP}}", &import_map.to_string())
        .replace("{{PLAN_DATA}}", &json)
        .replace("{{VIEW_JS}}", VIEW_JS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_keeps_six_significant_digits() {
        assert_eq!(round(1.23456789), 1.23457);
        assert_eq!(round(-0.000123456789), -0.000123457);
        assert_eq!(round(2500.0), 2500.0);
        assert_eq!(round(0.0), 0.0);
    }

    #[test]
    fn page_embeds_decimated_plan_and_fetches_nothing() {
        let robot =
            Robot::from_json_str(include_str!("../../../data/robots/chapter.json")).unwrap();
        let n = 1000;
        let frames = PlanFrames {
            t: (0..n).map(|k| k as f64 * 0.01).collect(),
            pose: (0..n)
                .map(|k| [1.6 - 1e-4 * k as f64, 0.2, 0.6, 0.0, 0.0, 0.0])
                .collect(),
            lengths: vec![[1.0; 6]; n],
            forces: vec![[100.0, -200.0, 0.0, 0.0, 0.0, 2500.0]; n],
        };
        let page = html(
            &robot,
            &frames,
            &ViewOptions {
                title: "a </script> title".into(),
                f_max: 2500.0,
                length_limits: Some([0.2, 3.0]),
                max_frames: 50,
            },
        );
        let start = page
            .find(r#"<script type="application/json" id="plan-data">"#)
            .unwrap();
        let json_start = page[start..].find('>').unwrap() + start + 1;
        let json_end = page[json_start..].find("</script>").unwrap() + json_start;
        let data: serde_json::Value = serde_json::from_str(&page[json_start..json_end]).unwrap();
        assert_eq!(data["samples_total"], 1000);
        assert_eq!(data["t"].as_array().unwrap().len(), 50);
        assert_eq!(data["title"], "a </script> title");
        assert_eq!(data["t"][49], 9.99);
        // Everything the page loads is inline: no src/href to anywhere.
        assert!(!page.contains("src=") && !page.contains("href="));
        assert!(page.contains(r#""three":"data:text/javascript;base64,"#));
        assert!(page.contains("three.js authors"));
    }

    #[test]
    fn inlined_sources_cannot_end_their_script_elements() {
        // The JS sources sit in <script> elements (data URLs are base64, safe anyway).
        assert!(!VIEW_JS.contains("</script"));
        assert!(THREE_LICENSE.contains("MIT"));
    }
}
