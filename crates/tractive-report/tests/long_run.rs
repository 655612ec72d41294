//! A ten-hour run (UDDS driven 27 times back to back, 36 990 samples, by an i3 with two strings
//! in parallel so that its pack lasts the 324 km: a run stops when the battery is empty): the
//! report stays under
//! 20 MB and is rendered in under 2 s, in debug and release builds alike (a debug build took
//! 0.23 s here). It prints the figures; the browser test measures the page's own drawing time.

use crate::common;

use std::time::Instant;

use common::{Run, embedded};
use tractive::vehicle::Vehicle;
use tractive_report::render_report;

const MAX_BYTES: usize = 20 * 1024 * 1024;
const MAX_SECONDS: f64 = 2.0;

#[test]
fn ten_hour_report_is_small_and_fast() {
    let text = tractive::presets::vehicle_toml("bmw-i3").unwrap();
    let text = text.replace("strings_in_parallel = 1 ", "strings_in_parallel = 2 ");
    let run = Run::of(Vehicle::from_toml_str(&text, "bmw-i3 ×2 strings", None).unwrap(), "udds", 27);
    let hours = run.summary.duration_s / 3600.0;
    assert!(hours > 10.0, "{hours} h");
    let started = Instant::now();
    let html = render_report(&run.view()).unwrap();
    let seconds = started.elapsed().as_secs_f64();
    let figs = embedded(&html, "figure-data");
    let kept: usize = figs.iter().map(|f| f["groups"][0]["index"].as_array().unwrap().len()).sum();
    println!(
        "10 h report ({} samples, {hours:.2} h): {:.2} MB, rendered in {seconds:.3} s ({} build); \
         {kept} points kept over {} figures",
        run.series.len(),
        html.len() as f64 / 1e6,
        if cfg!(debug_assertions) { "debug" } else { "release" },
        figs.len()
    );
    assert!(html.len() < MAX_BYTES, "{} bytes", html.len());
    assert!(seconds < MAX_SECONDS, "{seconds} s");
}
