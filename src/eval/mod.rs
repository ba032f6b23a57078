//! `closedlight eval`: JSON lines in, one JSON line out per input line, in order.
//!
//! Input (one object per line):
//!
//! ```json
//! {"method": "phong-exact", "light": {"corner": [0,0,2], "edge1": [1,0,0], "edge2": [0,1,0],
//!  "radiance": [1,1,1]}, "p": [0,0,0], "n": [0,0,1], "r": [0,0,1], "shininess": 20}
//! ```
//!
//! `light` is a rectangle (`corner`, `edge1`, `edge2`, `radiance`), a point
//! (`position`, `normal`, `intensity`) or a line (`start`, `edge`, `normal`,
//! `intensity`), each with an optional `"two_sided": true`; a rectangle
//! may take `"texture": FILE` (PNG from sRGB, EXR or Radiance HDR linear;
//! docs/math.md section 17), which the textured methods
//! (`lambert-textured-*`, `phong-textured-*`) and Monte Carlo honour and the
//! constant-light closed forms refuse. `r` and
//! `shininess` are required by `phong-*` methods; for `mc-*` methods they
//! select the lobe integral `S` instead of the irradiance `E`. `seed`
//! (integer) seeds Monte Carlo.
//!
//! Environment lines (methods `env-*`, see [`crate::technique::EnvMethod`]):
//!
//! ```json
//! {"method": "env-dct:4", "env": "assets/env/studio.exr", "n": [0,1,0], "cube_size": 64}
//! ```
//!
//! `env` is an equirect path (Mitsuba convention) or an array of six face
//! paths; `cube_size` (default 64) is the face size `M`. Each map is loaded
//! once per batch (and its precomputed data once per machine, through the
//! cache). Output `rgb` is the irradiance `E(n)` in the map's units.
//!
//! Glossy environment lines (methods `env-phong-*`, see
//! [`crate::technique::EnvPhongMethod`]) add the mirror direction and the
//! shininess (rounded, clamped to 10000):
//!
//! ```json
//! {"method": "env-phong-blocks:8", "env": "assets/env/studio.exr", "n": [0,1,0],
//!  "r": [0.6,0.8,0], "shininess": 64, "cube_size": 64}
//! ```
//!
//! Output `rgb` is the lobe integral `S_env(n, R, s)` before any material
//! factor (docs/math.md section 14).
//!
//! Output: `{"rgb": [r,g,b]}`, plus `"stderr"` for Monte Carlo; a line that
//! cannot be evaluated yields `{"error": "..."}` and the batch goes on.

pub mod gpu;

use crate::env::cache::Cache;
use crate::env::{DEFAULT_CUBE_SIZE, EnvSource, Environment};
use crate::shading::light_texture::LightTexture;
use crate::shading::{Emitter, Lobe};
use crate::technique::{AreaMethod, evaluate_area};
use crate::technique::{EnvMethod, EnvPhongMethod, TexturedMethod, evaluate_textured};
use glam::DVec3;
use serde_json::{Map, Value, json};
use std::collections::HashMap;
use std::io::{self, BufRead, Write};
use std::path::PathBuf;
use std::sync::Arc;

type Obj = Map<String, Value>;

fn vec3(o: &Obj, key: &str) -> Result<DVec3, String> {
    let v = o.get(key).ok_or_else(|| format!("missing \"{key}\""))?;
    let a = v
        .as_array()
        .filter(|a| a.len() == 3)
        .ok_or_else(|| format!("\"{key}\" must be an array of 3 numbers"))?;
    let mut out = [0.0; 3];
    for (i, x) in a.iter().enumerate() {
        out[i] = x
            .as_f64()
            .ok_or_else(|| format!("\"{key}\" must be an array of 3 numbers"))?;
    }
    Ok(DVec3::from_array(out))
}

fn check_keys(o: &Obj, allowed: &[&str], what: &str) -> Result<(), String> {
    for k in o.keys() {
        if !allowed.contains(&k.as_str()) {
            return Err(format!(
                "unknown key \"{k}\" in {what} (allowed: {})",
                allowed.join(", ")
            ));
        }
    }
    Ok(())
}

/// A light texture, read once per process and path.
fn load_texture(path: &std::path::Path) -> Result<Arc<LightTexture>, String> {
    static LOADED: std::sync::Mutex<Vec<(PathBuf, Arc<LightTexture>)>> =
        std::sync::Mutex::new(Vec::new());
    let mut loaded = LOADED.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, t)) = loaded.iter().find(|(p, _)| p == path) {
        return Ok(t.clone());
    }
    let t = LightTexture::load(path).map_err(|e| e.to_string())?;
    loaded.push((path.to_path_buf(), t.clone()));
    Ok(t)
}

/// Parses the `light` object of an input line.
pub fn parse_light(v: &Value) -> Result<Emitter, String> {
    let o = v.as_object().ok_or("\"light\" must be an object")?;
    let two_sided = match o.get("two_sided") {
        None => false,
        Some(b) => b.as_bool().ok_or("\"two_sided\" must be true or false")?,
    };
    let light = if o.contains_key("corner") {
        check_keys(
            o,
            &[
                "corner",
                "edge1",
                "edge2",
                "radiance",
                "two_sided",
                "texture",
            ],
            "light",
        )?;
        let light = Emitter::new(
            vec3(o, "corner")?,
            vec3(o, "edge1")?,
            vec3(o, "edge2")?,
            vec3(o, "radiance")?.to_array(),
        );
        match o.get("texture") {
            None => light,
            Some(t) => {
                let path = t.as_str().ok_or("\"texture\" must be a file name")?;
                let tex = load_texture(std::path::Path::new(path))?;
                light.and_then(|l| l.with_texture(tex))
            }
        }
    } else if o.contains_key("position") {
        check_keys(
            o,
            &["position", "normal", "intensity", "two_sided"],
            "point light",
        )?;
        Emitter::point(
            vec3(o, "position")?,
            vec3(o, "normal")?,
            vec3(o, "intensity")?.to_array(),
        )
    } else if o.contains_key("start") {
        check_keys(
            o,
            &["start", "edge", "normal", "intensity", "two_sided"],
            "line light",
        )?;
        Emitter::line(
            vec3(o, "start")?,
            vec3(o, "edge")?,
            vec3(o, "normal")?,
            vec3(o, "intensity")?.to_array(),
        )
    } else {
        return Err(
            "\"light\" needs corner/edge1/edge2/radiance, position/normal/intensity, or start/edge/normal/intensity"
                .into(),
        );
    };
    Ok(light.map_err(|e| e.to_string())?.two_sided(two_sided))
}

/// Evaluates input lines, keeping each environment it loads for the lines
/// that follow.
pub struct Evaluator {
    cache: Option<Cache>,
    envs: HashMap<(EnvSource, usize), Result<Arc<Environment>, String>>,
    /// Where warnings (e.g. clamped texels) go, once per loaded map.
    warn: Box<dyn FnMut(&str)>,
}

impl Default for Evaluator {
    fn default() -> Self {
        Self::new(
            Cache::from_env(),
            Box::new(|w| eprintln!("closedlight: warning: {w}")),
        )
    }
}

impl Evaluator {
    pub fn new(cache: Option<Cache>, warn: Box<dyn FnMut(&str)>) -> Self {
        Evaluator {
            cache,
            envs: HashMap::new(),
            warn,
        }
    }

    /// Evaluates one input line; never panics on bad input.
    pub fn line(&mut self, line: &str) -> Value {
        match self.line_inner(line) {
            Ok(v) => v,
            Err(e) => json!({ "error": e }),
        }
    }

    fn line_inner(&mut self, line: &str) -> Result<Value, String> {
        match parse_line(line)? {
            Request::Area(a) => {
                let est = evaluate_area(a.method, &a.light, a.p, a.n, a.lobe, a.seed)
                    .map_err(|e| e.to_string())?;
                Ok(estimate_json(est))
            }
            Request::Textured(t) => {
                let est = evaluate_textured(t.method, &t.light, t.p, t.n, t.lobe)
                    .map_err(|e| e.to_string())?;
                Ok(estimate_json(est))
            }
            Request::Env(e) => {
                let env = self.environment(&e.source, e.cube_size)?;
                let est = env
                    .evaluate(e.method, e.n, e.seed)
                    .map_err(|e| e.to_string())?;
                Ok(estimate_json(est))
            }
            Request::Lobe(l) => {
                let env = self.environment(&l.env.source, l.env.cube_size)?;
                let est = env
                    .prepare_lobe(l.method)
                    .and_then(|p| p.eval(l.env.n, l.r, l.shininess, l.env.seed))
                    .map_err(|e| e.to_string())?;
                Ok(estimate_json(est))
            }
        }
    }

    /// The map `source` at face size `cube_size`, loaded on first use (its
    /// warnings reported once) and kept for the lines that follow.
    pub fn environment(
        &mut self,
        source: &EnvSource,
        cube_size: usize,
    ) -> Result<Arc<Environment>, String> {
        let key = (source.clone(), cube_size);
        if !self.envs.contains_key(&key) {
            let loaded =
                Environment::load(source, cube_size, self.cache.clone(), &mut |_, _, _| {})
                    .map(|env| {
                        for w in &env.warnings {
                            (self.warn)(w);
                        }
                        Arc::new(env)
                    })
                    .map_err(|e| e.to_string());
            self.envs.insert(key.clone(), loaded);
        }
        self.envs[&key].clone()
    }
}

fn estimate_json(est: crate::shading::Estimate) -> Value {
    let mut out = json!({ "rgb": est.rgb });
    if let Some(se) = est.stderr {
        out["stderr"] = json!(se);
    }
    out
}

/// An area input line, parsed and checked.
#[derive(Clone, Debug)]
pub struct AreaRequest {
    pub method: AreaMethod,
    pub light: Emitter,
    pub p: DVec3,
    pub n: DVec3,
    pub lobe: Option<Lobe>,
    pub seed: u64,
}

/// A textured-light input line (a `lambert-textured-*` or
/// `phong-textured-*` method), parsed.
#[derive(Clone, Debug)]
pub struct TexturedRequest {
    pub method: TexturedMethod,
    pub light: Emitter,
    pub p: DVec3,
    pub n: DVec3,
    pub lobe: Option<Lobe>,
}

/// An environment input line, parsed (`M`: its method; `()` for the map
/// and normal of a glossy line, whose method is its own).
#[derive(Clone, Debug)]
pub struct EnvRequest<M = EnvMethod> {
    pub method: M,
    pub source: EnvSource,
    pub cube_size: usize,
    pub n: DVec3,
    pub seed: u64,
}

/// A glossy environment input line, parsed: the map, `n` and seed as an
/// environment line's, with `r` and the shininess.
#[derive(Clone, Debug)]
pub struct LobeRequest {
    pub method: EnvPhongMethod,
    pub env: EnvRequest<()>,
    pub r: DVec3,
    pub shininess: f64,
}

/// One input line, parsed (the map of an environment line not loaded yet).
#[derive(Clone, Debug)]
pub enum Request {
    Area(AreaRequest),
    Textured(TexturedRequest),
    Env(EnvRequest),
    Lobe(LobeRequest),
}

/// Parses one input line; the error is the line's `{"error": ...}` text.
pub fn parse_line(line: &str) -> Result<Request, String> {
    let v: Value = serde_json::from_str(line).map_err(|e| format!("invalid JSON: {e}"))?;
    let o = v.as_object().ok_or("each line must be a JSON object")?;
    let method = o
        .get("method")
        .and_then(Value::as_str)
        .ok_or("missing \"method\" (a string)")?;
    // An environment line: an environment method's name, or an "env" map.
    let family = method.split_once(':').map_or(method, |(name, _)| name);
    if crate::methods::find(crate::methods::ENV_PHONG_METHODS, family).is_some() {
        lobe_request(o, method).map(Request::Lobe)
    } else if crate::methods::find(crate::methods::ENV_METHODS, family).is_some()
        || o.contains_key("env")
    {
        env_request(o, method).map(Request::Env)
    } else if crate::methods::find(crate::methods::TEXTURED_METHODS, family).is_some() {
        textured_request(o, method).map(Request::Textured)
    } else {
        area_request(o).map(Request::Area)
    }
}

fn textured_request(o: &Obj, method: &str) -> Result<TexturedRequest, String> {
    check_keys(
        o,
        &["method", "light", "p", "n", "r", "shininess"],
        "textured-light line",
    )?;
    let method: TexturedMethod = method
        .parse()
        .map_err(|e: crate::shading::ShadingError| e.to_string())?;
    let light = parse_light(o.get("light").ok_or("missing \"light\"")?)?;
    let lobe = lobe_fields(o)?;
    if lobe.is_some() && !method.is_phong() {
        return Err(format!(
            "{method} computes E and takes no \"r\"/\"shininess\""
        ));
    }
    Ok(TexturedRequest {
        method,
        light,
        p: vec3(o, "p")?,
        n: vec3(o, "n")?,
        lobe,
    })
}

/// The optional `r` and `shininess` of a line: both or neither.
fn lobe_fields(o: &Obj) -> Result<Option<Lobe>, String> {
    match (o.get("r"), o.get("shininess")) {
        (Some(_), Some(s)) => Ok(Some(Lobe {
            r: vec3(o, "r")?,
            shininess: s.as_f64().ok_or("\"shininess\" must be a number")?,
        })),
        (None, None) => Ok(None),
        _ => Err("\"r\" and \"shininess\" go together".into()),
    }
}

fn lobe_request(o: &Obj, method: &str) -> Result<LobeRequest, String> {
    check_keys(
        o,
        &["method", "env", "n", "r", "shininess", "cube_size", "seed"],
        "glossy environment line",
    )?;
    let method: EnvPhongMethod = method
        .parse()
        .map_err(|e: crate::env::EnvError| e.to_string())?;
    let shininess = o
        .get("shininess")
        .ok_or("missing \"shininess\"")?
        .as_f64()
        .filter(|s| s.is_finite() && *s >= 0.0)
        .ok_or("\"shininess\" must be a finite number >= 0")?;
    Ok(LobeRequest {
        method,
        env: env_fields(o, ())?,
        r: vec3(o, "r")?,
        shininess,
    })
}

fn env_request(o: &Obj, method: &str) -> Result<EnvRequest, String> {
    check_keys(
        o,
        &["method", "env", "n", "cube_size", "seed"],
        "environment line",
    )?;
    let method: EnvMethod = method
        .parse()
        .map_err(|e: crate::env::EnvError| e.to_string())?;
    env_fields(o, method)
}

/// The map, `cube_size`, `n` and seed of an environment line.
fn env_fields<M>(o: &Obj, method: M) -> Result<EnvRequest<M>, String> {
    let source = match o
        .get("env")
        .ok_or("missing \"env\" (a path, or an array of six face paths)")?
    {
        Value::String(p) => EnvSource::Equirect(PathBuf::from(p)),
        Value::Array(a) if a.len() == 6 && a.iter().all(Value::is_string) => {
            EnvSource::Faces(Box::new(std::array::from_fn(|i| {
                PathBuf::from(a[i].as_str().unwrap_or_default())
            })))
        }
        _ => return Err("\"env\" must be a path, or an array of six face paths".into()),
    };
    let cube_size = match o.get("cube_size") {
        None => DEFAULT_CUBE_SIZE,
        Some(v) => v
            .as_u64()
            .and_then(|x| usize::try_from(x).ok())
            .ok_or("\"cube_size\" must be a positive integer")?,
    };
    Ok(EnvRequest {
        method,
        source,
        cube_size,
        n: vec3(o, "n")?,
        seed: seed(o)?,
    })
}

fn seed(o: &Obj) -> Result<u64, String> {
    match o.get("seed") {
        None => Ok(0),
        Some(s) => s
            .as_u64()
            .ok_or_else(|| "\"seed\" must be a non-negative integer".to_string()),
    }
}

fn area_request(o: &Obj) -> Result<AreaRequest, String> {
    check_keys(
        o,
        &["method", "light", "p", "n", "r", "shininess", "seed"],
        "input line",
    )?;
    let method: AreaMethod = o
        .get("method")
        .and_then(Value::as_str)
        .ok_or("missing \"method\" (a string)")?
        .parse()
        .map_err(|e: crate::shading::ShadingError| e.to_string())?;
    let light = parse_light(o.get("light").ok_or("missing \"light\"")?)?;
    let p = vec3(o, "p")?;
    let n = vec3(o, "n")?;
    let lobe = lobe_fields(o)?;
    if lobe.is_some() && !method.is_phong() && !method.is_monte_carlo() {
        return Err(format!(
            "{method} computes E and takes no \"r\"/\"shininess\""
        ));
    }
    Ok(AreaRequest {
        method,
        light,
        p,
        n,
        lobe,
        seed: seed(o)?,
    })
}

/// Reads JSON lines from `input` and writes one result line per input line.
/// Errors only if reading or writing fails.
pub fn eval_stream(input: impl BufRead, mut output: impl Write) -> io::Result<()> {
    let mut evaluator = Evaluator::default();
    for line in input.lines() {
        let line = line?;
        let v = evaluator.line(&line);
        serde_json::to_writer(&mut output, &v)?;
        output.write_all(b"\n")?;
    }
    output.flush()
}
