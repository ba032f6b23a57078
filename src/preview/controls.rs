//! The preview's keys (switching methods and their parameters, toggling
//! shadows, background and the error view) and its on-screen text.

use anyhow::Result;
use closedlight::methods::{
    AREA_METHODS, ENV_METHODS, ENV_PHONG_METHODS, ENV_PREFIX, Entry, NONE_NAME, TEXTURED_METHODS,
};
use closedlight::render::{Background, RenderSettings, Timings};

/// The keys, as `view --help` and the `h` overlay list them.
pub const KEYS: &[(&str, &str)] = &[
    ("a / A", "next / previous area method"),
    ("e / E", "next / previous environment method"),
    (
        "+ / -",
        "the environment method's parameter (K, L, R or N) up / down",
    ),
    (
        "g / G",
        "next / previous glossy environment method (the map in specular materials)",
    ),
    ("t / T", "next / previous textured-light method"),
    ("s", "next shadow mode (off, pcss, rt:1, rt:4, rt:16)"),
    (
        "[ / ]",
        "the sky half an hour earlier / later (with --sky; made beside the frames)",
    ),
    ("b", "background: environment / black"),
    (
        "m",
        "motion tier: off, 1e-1, 1e-2, 1e-3 (the error a moving frame may take)",
    ),
    (
        "x",
        "error view: false-colour error against the exact reference, unshadowed",
    ),
    ("h", "this key list"),
    ("drag, wheel", "orbit, dolly"),
    ("Esc", "quit"),
];

/// The key list as one paragraph of `--help`.
pub fn keys_help() -> String {
    let mut s = String::from("Keys:");
    for (k, what) in KEYS {
        s += &format!("\n  {k:<12} {what}");
    }
    s
}

/// What the keys change, beside the render settings.
#[derive(Clone)]
pub struct Controls {
    /// The area methods as on the command line (each GPU method, one with
    /// a parameter at the middle of its sweep, the started one in its place).
    area: Vec<String>,
    area_i: usize,
    env: Vec<&'static Entry>,
    env_i: usize,
    /// The current environment method's parameter.
    env_param: Option<usize>,
    /// The glossy environment methods as on the command line (`none`,
    /// `prefiltered:32`, ...: each GPU method at the middle of its sweep,
    /// the one the preview started with in its place).
    glossy: Vec<String>,
    glossy_i: usize,
    /// The textured-light methods, the same way.
    textured: Vec<String>,
    textured_i: usize,
    has_env: bool,
    pub help: bool,
    pub error_view: bool,
    /// The background the `b` key returns to, and whether it is black now.
    background: Background,
    black: bool,
}

fn gpu_names(t: &'static [Entry]) -> impl Iterator<Item = &'static Entry> {
    t.iter().filter(|e| e.gpu.is_some())
}

/// `table`'s GPU methods as the command line writes them (without
/// `prefix`), each at the middle of its sweep but the one the preview
/// started with (`started`, as written), which keeps its parameter; and
/// the position of `started`'s entry (0: `none`).
fn frame_choices(
    table: &'static [Entry],
    prefix: &str,
    started: Option<String>,
) -> (Vec<String>, usize) {
    let started = started.map(|st| st.strip_prefix(prefix).unwrap_or(&st).to_string());
    let list: Vec<String> = gpu_names(table)
        .map(|e| {
            let name = e.name.strip_prefix(prefix).unwrap_or(e.name);
            match (&started, e.param) {
                (Some(st), _) if st.split(':').next() == Some(name) => st.clone(),
                (_, Some(p)) => {
                    let v = e.sweep.get(e.sweep.len() / 2).copied().unwrap_or(p.min);
                    let spelled = closedlight::methods::spell(e, v);
                    spelled.strip_prefix(prefix).unwrap_or(&spelled).to_string()
                }
                (_, None) => name.to_string(),
            }
        })
        .collect();
    let at = started
        .and_then(|st| list.iter().position(|g| *g == st))
        .unwrap_or(0);
    (list, at)
}

impl Controls {
    /// The controls for the methods `settings` starts with.
    pub fn new(settings: &RenderSettings, has_env: bool) -> Controls {
        let (area, area_i) = frame_choices(
            AREA_METHODS,
            "",
            settings.area_method.map(|m| m.to_string()),
        );
        let env: Vec<&Entry> = gpu_names(ENV_METHODS).collect();
        let (env_name, env_param) = settings
            .env_method
            .map_or((NONE_NAME, None), |m| m.registry_name());
        let (glossy, glossy_i) = frame_choices(
            ENV_PHONG_METHODS,
            closedlight::technique::env_phong::PREFIX,
            settings.env_phong_method.map(|m| m.to_string()),
        );
        let (textured, textured_i) = frame_choices(
            TEXTURED_METHODS,
            "",
            settings.textured_method.map(|m| m.to_string()),
        );
        Controls {
            glossy,
            glossy_i,
            textured,
            textured_i,
            area_i,
            area,
            env_i: env.iter().position(|e| e.name == env_name).unwrap_or(0),
            env,
            env_param,
            has_env,
            help: false,
            error_view: false,
            background: settings.background,
            black: false,
        }
    }

    /// The area method's name as on the command line.
    pub fn area_name(&self) -> &str {
        &self.area[self.area_i]
    }

    /// The environment method as on the command line (`sh:2`, `none`).
    pub fn env_name(&self) -> String {
        let e = self.env[self.env_i];
        let name = e.name.strip_prefix(ENV_PREFIX).unwrap_or(e.name);
        match (e.param, self.env_param) {
            (Some(_), Some(v)) => {
                let spelled = closedlight::methods::spell(e, v);
                spelled
                    .strip_prefix(ENV_PREFIX)
                    .unwrap_or(&spelled)
                    .to_string()
            }
            _ => name.to_string(),
        }
    }

    /// Writes the current methods into `s`.
    fn apply(&self, s: &mut RenderSettings) -> Result<()> {
        let area = self.area_name();
        s.area_method = closedlight::technique::AreaMethod::parse_frame(area)
            .map_err(|e| anyhow::anyhow!("{area}: {e}"))?;
        s.env_method = if self.has_env {
            closedlight::technique::EnvMethod::parse_frame(&self.env_name())
                .map_err(|e| anyhow::anyhow!("{}: {e}", self.env_name()))?
        } else {
            None
        };
        let textured = &self.textured[self.textured_i];
        s.textured_method = closedlight::technique::TexturedMethod::parse_frame(textured)
            .map_err(|e| anyhow::anyhow!("{textured}: {e}"))?;
        let glossy = &self.glossy[self.glossy_i];
        // No environment method: no environment, its reflections too.
        s.env_phong_method = if self.has_env && s.env_method.is_some() {
            closedlight::technique::EnvPhongMethod::parse_frame(glossy)
                .map_err(|e| anyhow::anyhow!("{glossy}: {e}"))?
        } else {
            None
        };
        Ok(())
    }

    /// Moves the environment selection by `step` entries, giving the new
    /// method the middle of its sweep as parameter.
    fn step_env(&mut self, step: isize) {
        let n = self.env.len() as isize;
        self.env_i = (self.env_i as isize + step).rem_euclid(n) as usize;
        let e = self.env[self.env_i];
        self.env_param = e
            .param
            .map(|p| e.sweep.get(e.sweep.len() / 2).copied().unwrap_or(p.min));
    }

    /// The parameter one step along the method's sweep list.
    fn step_param(&mut self, up: bool) {
        let e = self.env[self.env_i];
        let (Some(p), Some(v)) = (e.param, self.env_param) else {
            return;
        };
        let list: Vec<usize> = e
            .sweep
            .iter()
            .copied()
            .filter(|&x| x <= p.gpu_max)
            .collect();
        let next = if up {
            list.iter().copied().find(|&x| x > v)
        } else {
            list.iter().rev().copied().find(|&x| x < v)
        };
        if let Some(x) = next {
            self.env_param = Some(x);
        }
    }

    /// Applies key `key` to the controls and `s`; whether anything changed.
    pub fn key(&mut self, key: &str, s: &mut RenderSettings) -> Result<bool> {
        let n = self.area.len() as isize;
        match key {
            "a" | "A" => {
                let step = if key == "a" { 1 } else { -1 };
                self.area_i = (self.area_i as isize + step).rem_euclid(n) as usize;
            }
            "e" | "E" if self.has_env => self.step_env(if key == "e" { 1 } else { -1 }),
            "g" | "G" if self.has_env => {
                let step = if key == "g" { 1 } else { -1 };
                let k = self.glossy.len() as isize;
                self.glossy_i = (self.glossy_i as isize + step).rem_euclid(k) as usize;
            }
            "t" | "T" => {
                let step = if key == "t" { 1 } else { -1 };
                let k = self.textured.len() as isize;
                self.textured_i = (self.textured_i as isize + step).rem_euclid(k) as usize;
            }
            "+" | "=" if self.has_env => self.step_param(true),
            "-" if self.has_env => self.step_param(false),
            "s" => {
                // The registry's modes at its timed ray counts, in turn.
                let cycle = closedlight::technique::shadows::gpu_modes(|e| e.timing);
                let i = cycle.iter().position(|&m| m == s.shadows);
                s.shadows = cycle[i.map_or(0, |i| (i + 1) % cycle.len())];
            }
            "b" => {
                self.black = !self.black;
                s.background = if self.black {
                    Background::Colour([0.0; 3])
                } else {
                    self.background
                };
            }
            "x" => self.error_view = !self.error_view,
            "h" => self.help = !self.help,
            _ => return Ok(false),
        }
        self.apply(s)?;
        Ok(true)
    }

    /// The overlay's lines.
    pub fn lines(
        &self,
        s: &RenderSettings,
        t: Option<&Timings>,
        fps: f64,
        note: &str,
    ) -> Vec<String> {
        // The motion tier may shade a moving frame by another area method
        // than the one chosen: the line names the frame's (the still
        // frames name the one chosen; the budget line names the tier).
        let chosen = closedlight::technique::AreaMethod::parse_frame(self.area_name());
        let area = match s.area_method {
            Some(m) if chosen.ok().flatten() != Some(m) => {
                format!("{m} (moving)")
            }
            _ => self.area_name().to_string(),
        };
        let mut v = vec![format!(
            "area {area}   textured {}   env {}   glossy {}",
            self.textured[self.textured_i],
            if self.has_env {
                self.env_name()
            } else {
                "none (no map)".into()
            },
            if self.has_env {
                self.glossy[self.glossy_i].as_str()
            } else {
                "none"
            }
        )];
        if let Some(t) = t {
            v.push(format!(
                "shadow {:.2}  gbuffer {:.2}  lighting {:.2}  denoise {:.2}  tonemap {:.2} ms",
                t.shadow_ms, t.gbuffer_ms, t.lighting_ms, t.denoise_ms, t.tonemap_ms
            ));
            v.push(format!(
                "GPU {:.2} ms   {fps:.1} fps   {}x{}",
                t.total_ms, s.width, s.height
            ));
        }
        v.push(format!(
            "shadows {}   background {}{}   h: keys",
            {
                // The ratio's filter applies to ray-traced shadows only.
                let filtered = match (s.shadows.technique().traces_rays(), s.denoise) {
                    (true, d) if d != closedlight::render::Denoise::Off => format!(", denoise {d}"),
                    _ => String::new(),
                };
                match s.accumulate {
                    Some(k) => {
                        format!("{}{filtered} (still: {} samples a pixel)", s.shadows, k + 1)
                    }
                    None => format!("{}{filtered}", s.shadows),
                }
            },
            match (s.background, self.has_env) {
                (Background::Environment { .. }, true) if s.env_rotation_deg != 0.0 => {
                    format!("environment (turned {:.1} deg)", s.env_rotation_deg)
                }
                (Background::Environment { .. }, _) => "environment".into(),
                (Background::Colour(_), _) => "colour".into(),
            },
            if self.error_view { "   ERROR VIEW" } else { "" }
        ));
        if !note.is_empty() {
            v.push(note.to_string());
        }
        if self.help {
            v.extend(KEYS.iter().map(|(k, w)| format!("{k:<12} {w}")));
        }
        v
    }
}

/// `lines` drawn in white on dark grey with the embedded DejaVu Sans:
/// RGBA8, `width` by 16 pixels a line.
pub fn text_image(lines: &[String], width: u32) -> image::RgbaImage {
    use plotters::prelude::*;
    closedlight::report::gpu_error::plot::register_font();
    let h = 16 * lines.len() as u32 + 6;
    let mut rgb = vec![0u8; (width * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, h)).into_drawing_area();
        let _ = root.fill(&RGBColor(24, 24, 28));
        let font = ("sans-serif", 13).into_font().color(&WHITE);
        for (i, l) in lines.iter().enumerate() {
            let _ = root.draw(&Text::new(l.clone(), (6, 3 + 16 * i as i32), font.clone()));
        }
        let _ = root.present();
    }
    image::RgbaImage::from_fn(width, h, |x, y| {
        let i = ((y * width + x) * 3) as usize;
        image::Rgba([rgb[i], rgb[i + 1], rgb[i + 2], 255])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The methods that `n` presses of `key` visit (`name` of each frame's
    /// settings), from the defaults with `render`'s environment method.
    fn visit(key: &str, n: usize, name: impl Fn(&RenderSettings) -> String) -> Vec<String> {
        let mut s = RenderSettings {
            env_method: closedlight::technique::EnvMethod::parse_frame(
                closedlight::methods::defaults::RENDER_ENV,
            )
            .unwrap(),
            ..RenderSettings::default()
        };
        let mut c = Controls::new(&s, true);
        (0..n)
            .map(|_| {
                c.key(key, &mut s).unwrap();
                name(&s)
            })
            .collect()
    }

    fn gpu_set(table: &'static [Entry]) -> std::collections::BTreeSet<String> {
        gpu_names(table).map(|e| e.name.to_string()).collect()
    }

    /// A method key, its kind's table and the name of the frame's method.
    type KeyKind = (
        &'static str,
        &'static [Entry],
        Box<dyn Fn(&RenderSettings) -> String>,
    );

    /// Each method key steps through every GPU method of its kind's
    /// registry table (`none` included) and comes back to the start.
    #[test]
    fn the_method_keys_visit_every_gpu_method_of_their_kind() {
        let family = |n: Option<String>| {
            n.map_or(NONE_NAME.to_string(), |n| {
                n.split(':').next().unwrap_or_default().to_string()
            })
        };
        let kinds: [KeyKind; 5] = [
            (
                "a",
                AREA_METHODS,
                Box::new(move |s| family(s.area_method.map(|m| m.to_string()))),
            ),
            (
                "t",
                TEXTURED_METHODS,
                Box::new(move |s| family(s.textured_method.map(|m| m.to_string()))),
            ),
            (
                "e",
                ENV_METHODS,
                Box::new(move |s| family(s.env_method.map(|m| m.to_string()))),
            ),
            (
                "g",
                ENV_PHONG_METHODS,
                Box::new(move |s| family(s.env_phong_method.map(|m| m.to_string()))),
            ),
            (
                "s",
                closedlight::methods::SHADOW_METHODS,
                Box::new(|s| s.shadows.entry().name.to_string()),
            ),
        ];
        for (key, table, name) in kinds {
            // A method with a parameter once, but shadows: every ray count
            // the registry times.
            let n = if key == "s" {
                closedlight::technique::shadows::gpu_modes(|e| e.timing).len()
            } else {
                gpu_names(table).count()
            };
            let seen = visit(key, 2 * n, name);
            let got: std::collections::BTreeSet<String> = seen.iter().cloned().collect();
            assert_eq!(got, gpu_set(table), "key {key}: {seen:?}");
            assert_eq!(seen[..n], seen[n..], "key {key} cycles");
        }
    }

    /// The overlay names the area method a frame was shaded by: the one
    /// chosen when still, the motion tier's when a moving frame took
    /// another.
    #[test]
    fn the_overlay_names_the_frames_area_method() {
        let s = RenderSettings {
            area_method: closedlight::technique::AreaMethod::parse_frame(
                closedlight::methods::defaults::AREA,
            )
            .unwrap(),
            ..RenderSettings::default()
        };
        let c = Controls::new(&s, true);
        let chosen = c.area_name().to_string();
        let first = |s: &RenderSettings| c.lines(s, None, 0.0, "").remove(0);
        assert!(
            first(&s).starts_with(&format!("area {chosen}   ")),
            "{}",
            first(&s)
        );
        let moving = closedlight::render::budget::motion_settings(&s, 2);
        let tier = moving.area_method.expect("an area method").to_string();
        assert_ne!(tier, chosen, "the default area method has a tier");
        let want = format!("area {tier} (moving)   ");
        assert!(first(&moving).starts_with(&want), "{}", first(&moving));
    }
}
