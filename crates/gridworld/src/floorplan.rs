//! HouseExpo floor plans: parsing, validation, writing and rasterisation.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::error::{GridError, Result, io_err};
use crate::grid::{FREE, GridSpec, OCCUPIED, OccupancyGrid};

/// Axis-aligned bounding box in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BBox {
    /// Lower-left corner.
    pub min: [f64; 2],
    /// Upper-right corner.
    pub max: [f64; 2],
}

impl BBox {
    /// Area in square metres.
    pub fn area(&self) -> f64 {
        (self.max[0] - self.min[0]).max(0.0) * (self.max[1] - self.min[1]).max(0.0)
    }
}

/// A HouseExpo floor plan.
///
/// `verts` is one polygon in metres (closing edge implied; a repeated first vertex is harmless);
/// holes are joined to the outer boundary by zero-width slits (an edge walked out and back), which
/// [`FloorPlan::rasterize`] erases. `room_category` maps a room name to boxes
/// `[x_min, y_min, x_max, y_max]`. `bbox` is kept as given; rasterisation uses the bounding box of
/// the vertices ([`FloorPlan::vertex_bbox`]) because hand-made files often carry a stale one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorPlan {
    /// Polygon vertices in metres.
    pub verts: Vec<[f64; 2]>,
    /// Plan identifier.
    pub id: String,
    /// Room name -> bounding boxes `[x_min, y_min, x_max, y_max]`.
    pub room_category: BTreeMap<String, Vec<[f64; 4]>>,
    /// Number of rooms.
    pub room_num: usize,
    /// Bounding box as stored in the file.
    pub bbox: BBox,
}

/// Options of [`FloorPlan::rasterize`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RasterOptions {
    /// Cells per metre (25 in the paper).
    pub resolution: f64,
    /// Width of the obstacle border added on every side, in cells (10 in the paper).
    pub padding_cells: usize,
    /// Refuse maps with more cells than this.
    pub max_cells: usize,
}

impl Default for RasterOptions {
    fn default() -> Self {
        RasterOptions {
            resolution: 25.0,
            padding_cells: 10,
            max_cells: 16_000_000,
        }
    }
}

fn field_err(source: &str, field: impl Into<String>, reason: impl Into<String>) -> GridError {
    GridError::InvalidField {
        source_name: source.to_string(),
        field: field.into(),
        reason: reason.into(),
    }
}

/// The largest coordinate magnitude of a floor plan or map origin: 1e6 m (1000 km). Beyond it
/// the 0.04 m cells are no longer resolved exactly by `f64` arithmetic at useful precision
/// (areas and positions drift), so a larger one is refused, naming the field.
pub const MAX_COORD_M: f64 = 1e6;

/// The keys of a HouseExpo JSON plan; any other is an error.
pub const PLAN_KEYS: [&str; 5] = ["verts", "id", "room_category", "room_num", "bbox"];

/// The top-level entries of a JSON object in file order, duplicates kept (serde_json's `Value`
/// keeps only the last of a repeated key).
struct Entries(Vec<String>);

impl<'de> Deserialize<'de> for Entries {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Entries;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut m: A,
            ) -> std::result::Result<Entries, A::Error> {
                let mut keys = Vec::new();
                while let Some((k, _)) = m.next_entry::<String, serde::de::IgnoredAny>()? {
                    keys.push(k);
                }
                Ok(Entries(keys))
            }
        }
        d.deserialize_map(V)
    }
}

fn short_key(k: &str) -> String {
    if k.chars().count() > 60 {
        format!("`{}...`", k.chars().take(60).collect::<String>())
    } else {
        format!("`{k}`")
    }
}

fn num(source: &str, field: &str, v: &Value) -> Result<f64> {
    match v.as_f64() {
        Some(x) if x.is_finite() && x.abs() > MAX_COORD_M => Err(field_err(
            source,
            field,
            format!(
                "{} exceeds the limit of {MAX_COORD_M} m in magnitude (beyond it f64 cannot resolve the map's cells)",
                crate::error::short_num(x)
            ),
        )),
        Some(x) if x.is_finite() => Ok(x),
        Some(x) => Err(GridError::NonFinite {
            source_name: source.to_string(),
            field: field.to_string(),
            value: x,
        }),
        None => Err(field_err(
            source,
            field,
            format!("expected a number, got {v}"),
        )),
    }
}

fn point(source: &str, field: &str, v: &Value) -> Result<[f64; 2]> {
    let a = v.as_array().filter(|a| a.len() == 2).ok_or_else(|| {
        field_err(
            source,
            field,
            format!("expected a point [x, y] of 2 numbers, got {v}"),
        )
    })?;
    Ok([
        num(source, &format!("{field}[0]"), &a[0])?,
        num(source, &format!("{field}[1]"), &a[1])?,
    ])
}

impl FloorPlan {
    /// Parses HouseExpo JSON. `source_name` (usually the file name) is used in error messages.
    ///
    /// `verts` is required; `id` defaults to `source_name`, `room_category` to empty, `room_num` to
    /// the number of room boxes and `bbox` to the vertices' bounding box.
    pub fn from_json_str(text: &str, source_name: &str) -> Result<Self> {
        let root: Value = serde_json::from_str(text).map_err(|source| GridError::Json {
            source_name: source_name.to_string(),
            source,
        })?;
        let obj = root
            .as_object()
            .ok_or_else(|| field_err(source_name, "<root>", "expected a JSON object"))?;
        if let Some(k) = obj.keys().find(|k| !PLAN_KEYS.contains(&k.as_str())) {
            return Err(field_err(
                source_name,
                "<root>",
                format!(
                    "unknown key {}: a HouseExpo plan has the keys {}",
                    short_key(k),
                    PLAN_KEYS.join(", ")
                ),
            ));
        }
        if let Ok(Entries(keys)) = serde_json::from_str::<Entries>(text) {
            for (i, k) in keys.iter().enumerate() {
                if keys[..i].contains(k) {
                    return Err(field_err(
                        source_name,
                        k.as_str(),
                        "appears twice at the top level: which one is meant is unclear",
                    ));
                }
            }
        }
        let verts_v = obj
            .get("verts")
            .ok_or_else(|| field_err(source_name, "verts", "missing"))?;
        let arr = verts_v
            .as_array()
            .ok_or_else(|| field_err(source_name, "verts", "expected an array of [x, y]"))?;
        let mut verts = Vec::with_capacity(arr.len());
        for (i, v) in arr.iter().enumerate() {
            verts.push(point(source_name, &format!("verts[{i}]"), v)?);
        }
        let id = match obj.get("id") {
            None => source_name.to_string(),
            Some(Value::String(s)) => s.clone(),
            Some(Value::Number(n)) => n.to_string(),
            Some(v) => {
                return Err(field_err(
                    source_name,
                    "id",
                    format!("expected a string, got {v}"),
                ));
            }
        };
        let mut room_category = BTreeMap::new();
        if let Some(rc) = obj.get("room_category") {
            let rc = rc.as_object().ok_or_else(|| {
                field_err(
                    source_name,
                    "room_category",
                    "expected an object name -> boxes",
                )
            })?;
            for (name, boxes) in rc {
                let f = format!("room_category.{name}");
                let boxes = boxes
                    .as_array()
                    .ok_or_else(|| field_err(source_name, &f, "expected an array of boxes"))?;
                let mut out = Vec::with_capacity(boxes.len());
                for (j, b) in boxes.iter().enumerate() {
                    let fj = format!("{f}[{j}]");
                    let a = b.as_array().filter(|a| a.len() == 4).ok_or_else(|| {
                        field_err(source_name, &fj, "expected [x_min, y_min, x_max, y_max]")
                    })?;
                    let mut bx = [0.0; 4];
                    for k in 0..4 {
                        bx[k] = num(source_name, &format!("{fj}[{k}]"), &a[k])?;
                    }
                    out.push(bx);
                }
                room_category.insert(name.clone(), out);
            }
        }
        let room_num = match obj.get("room_num") {
            None => room_category.values().map(Vec::len).sum(),
            Some(v) => v.as_u64().ok_or_else(|| {
                field_err(
                    source_name,
                    "room_num",
                    format!("expected a non-negative integer, got {v}"),
                )
            })? as usize,
        };
        let bbox = match obj.get("bbox") {
            None => bbox_of(&verts),
            Some(b) => BBox {
                min: point(
                    source_name,
                    "bbox.min",
                    b.get("min")
                        .ok_or_else(|| field_err(source_name, "bbox.min", "missing"))?,
                )?,
                max: point(
                    source_name,
                    "bbox.max",
                    b.get("max")
                        .ok_or_else(|| field_err(source_name, "bbox.max", "missing"))?,
                )?,
            },
        };
        let plan = FloorPlan {
            verts,
            id,
            room_category,
            room_num,
            bbox,
        };
        plan.validate(source_name)?;
        Ok(plan)
    }

    /// Checks the polygon: at least 3 vertices, all coordinates finite.
    pub fn validate(&self, source_name: &str) -> Result<()> {
        if self.verts.len() < 3 {
            return Err(GridError::TooFewVertices {
                source_name: source_name.to_string(),
                count: self.verts.len(),
            });
        }
        for (i, v) in self.verts.iter().enumerate() {
            for (k, &c) in v.iter().enumerate() {
                if !c.is_finite() {
                    return Err(GridError::NonFinite {
                        source_name: source_name.to_string(),
                        field: format!("verts[{i}][{k}]"),
                        value: c,
                    });
                }
            }
        }
        Ok(())
    }

    /// Serialises to HouseExpo JSON.
    pub fn to_json_string(&self) -> String {
        // Serialising plain numbers, strings and maps cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Writes HouseExpo JSON to `path`.
    pub fn save_floor_plan(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        std::fs::write(path, self.to_json_string()).map_err(|e| io_err(path, e))
    }

    /// Bounding box of the vertices.
    pub fn vertex_bbox(&self) -> BBox {
        bbox_of(&self.verts)
    }

    /// All room boxes, `(name, [x_min, y_min, x_max, y_max])`.
    pub fn rooms(&self) -> Vec<(String, [f64; 4])> {
        self.room_category
            .iter()
            .flat_map(|(n, bs)| bs.iter().map(move |b| (n.clone(), *b)))
            .collect()
    }

    /// Rasterises the plan.
    ///
    /// A cell is free if its centre lies inside the polygon (even-odd rule) or if a polygon edge
    /// passes through the cell's interior (boundary pixels are free, so zero-width slits vanish);
    /// every other cell is occupied. The raster spans the vertices' bounding box plus
    /// `padding_cells` obstacle cells on every side, with `origin = bbox_min - padding / resolution`,
    /// so floor-plan coordinates are preserved exactly.
    pub fn rasterize(&self, opts: &RasterOptions) -> Result<OccupancyGrid> {
        self.validate(&self.id)?;
        if !(opts.resolution.is_finite() && opts.resolution > 0.0) {
            return Err(crate::error::config_err(
                "resolution",
                format!(
                    "must be a positive number of cells per metre, got {}",
                    opts.resolution
                ),
            ));
        }
        let bb = self.vertex_bbox();
        let res = opts.resolution;
        let pad = opts.padding_cells as f64;
        let wf = ((bb.max[0] - bb.min[0]) * res - 1e-9).ceil().max(1.0) + 2.0 * pad;
        let hf = ((bb.max[1] - bb.min[1]) * res - 1e-9).ceil().max(1.0) + 2.0 * pad;
        if wf * hf > opts.max_cells as f64 || wf.is_nan() || hf.is_nan() {
            return Err(GridError::TooLarge {
                source_name: self.id.clone(),
                width: wf,
                height: hf,
                max_cells: opts.max_cells,
            });
        }
        let spec = GridSpec {
            width: wf as usize,
            height: hf as usize,
            resolution: res,
            origin: [bb.min[0] - pad / res, bb.min[1] - pad / res],
        };
        let mut grid = OccupancyGrid::filled(spec, OCCUPIED);
        // Vertices in cell units.
        let pts: Vec<[f64; 2]> = self
            .verts
            .iter()
            .map(|v| [(v[0] - spec.origin[0]) * res, (v[1] - spec.origin[1]) * res])
            .collect();
        let n = pts.len();
        let edges = (0..n).map(|i| (pts[i], pts[(i + 1) % n]));
        // 1. Even-odd fill, sampled at cell centres.
        let mut xs: Vec<f64> = Vec::new();
        for iy in 0..spec.height {
            let y = iy as f64 + 0.5;
            xs.clear();
            for (a, b) in edges.clone() {
                if (a[1] > y) != (b[1] > y) {
                    xs.push(a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]));
                }
            }
            xs.sort_by(f64::total_cmp);
            for pair in xs.chunks_exact(2) {
                // Centres x = ix + 0.5 with pair[0] <= x < pair[1].
                let lo = (pair[0] - 0.5).ceil().max(0.0);
                let hi = (pair[1] - 0.5).ceil().min(spec.width as f64);
                let (lo, hi) = (lo as usize, hi as usize);
                if lo < hi {
                    let row = iy * spec.width;
                    grid.cells[row + lo..row + hi].fill(FREE);
                }
            }
        }
        // 2. Boundary cells: every cell whose (slightly shrunk) interior the edge passes through.
        const EPS: f64 = 1e-6;
        for (a, b) in edges {
            let (ylo, yhi) = (a[1].min(b[1]), a[1].max(b[1]));
            let iy0 = (ylo.floor() as i64).max(0);
            let iy1 = (yhi.floor() as i64).min(spec.height as i64 - 1);
            for iy in iy0..=iy1 {
                let (s0, s1) = (iy as f64 + EPS, iy as f64 + 1.0 - EPS);
                // Part of the segment inside the slab s0 < y < s1.
                let (xa, xb) = if (b[1] - a[1]).abs() < 1e-12 {
                    if a[1] > s0 && a[1] < s1 {
                        (a[0].min(b[0]), a[0].max(b[0]))
                    } else {
                        continue;
                    }
                } else {
                    let t0 = (s0 - a[1]) / (b[1] - a[1]);
                    let t1 = (s1 - a[1]) / (b[1] - a[1]);
                    let (tl, th) = (t0.min(t1).max(0.0), t0.max(t1).min(1.0));
                    if tl > th {
                        continue;
                    }
                    let x0 = a[0] + tl * (b[0] - a[0]);
                    let x1 = a[0] + th * (b[0] - a[0]);
                    (x0.min(x1), x0.max(x1))
                };
                // Cells with ix + EPS < x and x < ix + 1 - EPS for some x in [xa, xb].
                let lo = ((xa - 1.0 + EPS).floor() as i64 + 1).max(0);
                let hi = ((xb - EPS).ceil() as i64 - 1).min(spec.width as i64 - 1);
                let row = iy as usize * spec.width;
                for ix in lo..=hi {
                    grid.cells[row + ix as usize] = FREE;
                }
            }
        }
        Ok(grid)
    }
}

fn bbox_of(verts: &[[f64; 2]]) -> BBox {
    let mut bb = BBox {
        min: [f64::INFINITY; 2],
        max: [f64::NEG_INFINITY; 2],
    };
    for v in verts {
        for (k, &c) in v.iter().enumerate() {
            bb.min[k] = bb.min[k].min(c);
            bb.max[k] = bb.max[k].max(c);
        }
    }
    if verts.is_empty() {
        bb = BBox {
            min: [0.0; 2],
            max: [0.0; 2],
        };
    }
    bb
}

/// Loads a HouseExpo JSON floor plan from `path`.
pub fn load_floor_plan(path: impl AsRef<Path>) -> Result<FloorPlan> {
    let path = path.as_ref();
    let bytes = crate::error::read_regular_file(path, MAX_PLAN_BYTES)?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let image = matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("pgm" | "png")
        );
        field_err(
            &path.display().to_string(),
            "<file>",
            format!(
                "not UTF-8 text (byte {} is not), so not a HouseExpo JSON file{}",
                e.utf8_error().valid_up_to(),
                if image {
                    "; an image is given as a ROS map by the .yaml file that names it"
                } else {
                    ""
                }
            ),
        )
    })?;
    FloorPlan::from_json_str(&text, &path.display().to_string())
}

/// The largest HouseExpo JSON file read (64 MiB).
pub const MAX_PLAN_BYTES: u64 = 64 << 20;

/// Writes a floor plan as HouseExpo JSON (same as [`FloorPlan::save_floor_plan`]).
pub fn save_floor_plan(plan: &FloorPlan, path: impl AsRef<Path>) -> Result<()> {
    plan.save_floor_plan(path)
}
