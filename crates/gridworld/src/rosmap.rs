//! ROS `map_server` maps: a YAML description plus a PGM or PNG image.

use std::path::{Path, PathBuf};

use serde_norway::Value;

use crate::error::{GridError, Result, io_err};
use crate::grid::{CellClass, GridSpec, OccupancyGrid};

/// Pixel class ranks used while resampling: a coarse cell takes the highest rank among the source
/// pixels it overlaps (occupied beats unknown beats free).
const RANK_FREE: u8 = 0;
const RANK_UNKNOWN: u8 = 1;
const RANK_OCCUPIED: u8 = 2;

/// The parsed and validated contents of a ROS map YAML file.
#[derive(Debug, Clone, PartialEq)]
pub struct RosMapMeta {
    /// The image file, resolved relative to the YAML file.
    pub image: PathBuf,
    /// Metres per pixel.
    pub resolution: f64,
    /// Pose `[x, y, yaw]` of the lower-left pixel; yaw must be 0.
    pub origin: [f64; 3],
    /// Whether black means free.
    pub negate: bool,
    /// Occupancy probability above which a pixel is occupied.
    pub occupied_thresh: f64,
    /// Occupancy probability below which a pixel is free.
    pub free_thresh: f64,
}

fn field_err(src: &str, field: &str, reason: impl Into<String>) -> GridError {
    GridError::InvalidField {
        source_name: src.to_string(),
        field: field.to_string(),
        reason: reason.into(),
    }
}

fn yaml_num(src: &str, field: &str, v: &Value) -> Result<f64> {
    let x = v
        .as_f64()
        .ok_or_else(|| field_err(src, field, format!("expected a number, got {v:?}")))?;
    if !x.is_finite() {
        return Err(GridError::NonFinite {
            source_name: src.to_string(),
            field: field.to_string(),
            value: x,
        });
    }
    Ok(x)
}

/// The keys of a ROS `map_server` map YAML; any other is an error.
pub const ROS_MAP_KEYS: [&str; 7] = [
    "image",
    "resolution",
    "origin",
    "negate",
    "occupied_thresh",
    "free_thresh",
    "mode",
];

/// The deepest nesting of flow brackets (`[`, `{`) in a ROS map YAML: 4 (a real one nests 1
/// deep, `origin: [x, y, yaw]`). The YAML parser takes quadratic time in the nesting depth, so a
/// file of nested brackets is refused before it is parsed.
pub const MAX_YAML_NESTING: usize = 4;

/// Refuse YAML text whose flow brackets nest deeper than [`MAX_YAML_NESTING`] (a linear scan;
/// brackets inside quotes count too, which no real map YAML has).
fn check_yaml_shape(text: &str, src: &str) -> Result<()> {
    let mut depth = 0usize;
    for (line, l) in text.lines().enumerate() {
        for c in l.chars() {
            match c {
                '#' => break,
                '[' | '{' => {
                    depth += 1;
                    if depth > MAX_YAML_NESTING {
                        return Err(field_err(
                            src,
                            "<file>",
                            format!(
                                "line {}: brackets nest more than {MAX_YAML_NESTING} deep: not a ROS map YAML (whose values are a file name, numbers and `[x, y, yaw]`)",
                                line + 1
                            ),
                        ));
                    }
                }
                ']' | '}' => depth = depth.saturating_sub(1),
                _ => {}
            }
        }
    }
    Ok(())
}

/// Parses the YAML text of a ROS map; `yaml_path` resolves the image path and names errors.
pub fn parse_ros_map_yaml(text: &str, yaml_path: &Path) -> Result<RosMapMeta> {
    let src = yaml_path.display().to_string();
    check_yaml_shape(text, &src)?;
    let root: Value = serde_norway::from_str(text).map_err(|source| GridError::Yaml {
        source_name: src.clone(),
        source,
    })?;
    let map = root
        .as_mapping()
        .ok_or_else(|| field_err(&src, "<root>", "expected a mapping of keys"))?;
    for k in map.keys() {
        match k.as_str() {
            Some(k) if ROS_MAP_KEYS.contains(&k) => {}
            _ => {
                let name = k
                    .as_str()
                    .map(|k| {
                        let head: String = k.chars().take(60).collect();
                        if head.len() < k.len() {
                            format!("`{head}...`")
                        } else {
                            format!("`{k}`")
                        }
                    })
                    .unwrap_or_else(|| "a key that is not a string".to_string());
                return Err(field_err(
                    &src,
                    "<root>",
                    format!(
                        "unknown key {name}: a ROS map YAML has the keys {}",
                        ROS_MAP_KEYS.join(", ")
                    ),
                ));
            }
        }
    }
    let get = |k: &str| map.get(Value::String(k.to_string()));
    let image = get("image")
        .ok_or_else(|| field_err(&src, "image", "missing"))?
        .as_str()
        .ok_or_else(|| field_err(&src, "image", "expected a file name"))?;
    let resolution = yaml_num(
        &src,
        "resolution",
        get("resolution").ok_or_else(|| field_err(&src, "resolution", "missing"))?,
    )?;
    if resolution <= 0.0 {
        return Err(field_err(
            &src,
            "resolution",
            format!("must be > 0 m/pixel, got {resolution}"),
        ));
    }
    let origin_v = get("origin").ok_or_else(|| field_err(&src, "origin", "missing"))?;
    let seq = origin_v
        .as_sequence()
        .filter(|s| s.len() == 3 || s.len() == 2)
        .ok_or_else(|| field_err(&src, "origin", "expected [x, y, yaw]"))?;
    let mut origin = [0.0; 3];
    for (i, v) in seq.iter().enumerate() {
        origin[i] = yaml_num(&src, &format!("origin[{i}]"), v)?;
        if origin[i].abs() > crate::floorplan::MAX_COORD_M {
            return Err(field_err(
                &src,
                &format!("origin[{i}]"),
                format!(
                    "{} exceeds the limit of {} m in magnitude (beyond it f64 cannot resolve the map's cells)",
                    crate::error::short_num(origin[i]),
                    crate::floorplan::MAX_COORD_M
                ),
            ));
        }
    }
    if origin[2].abs() > 1e-9 {
        return Err(field_err(
            &src,
            "origin[2]",
            "a rotated map (yaw != 0) is not supported",
        ));
    }
    let negate = match get("negate") {
        None => false,
        Some(Value::Bool(b)) => *b,
        Some(v) => match v.as_i64() {
            Some(0) => false,
            Some(1) => true,
            _ => {
                return Err(field_err(
                    &src,
                    "negate",
                    format!("expected 0 or 1, got {v:?}"),
                ));
            }
        },
    };
    let occupied_thresh = yaml_num(
        &src,
        "occupied_thresh",
        get("occupied_thresh").ok_or_else(|| field_err(&src, "occupied_thresh", "missing"))?,
    )?;
    let free_thresh = yaml_num(
        &src,
        "free_thresh",
        get("free_thresh").ok_or_else(|| field_err(&src, "free_thresh", "missing"))?,
    )?;
    if !(0.0..=1.0).contains(&occupied_thresh) || !(0.0..=1.0).contains(&free_thresh) {
        return Err(field_err(
            &src,
            "occupied_thresh",
            "thresholds must lie in [0, 1]",
        ));
    }
    if free_thresh > occupied_thresh {
        return Err(field_err(
            &src,
            "free_thresh",
            "must not exceed occupied_thresh",
        ));
    }
    if let Some(m) = get("mode") {
        match m.as_str() {
            Some("trinary") => {}
            Some(other) => {
                return Err(field_err(
                    &src,
                    "mode",
                    format!("only `trinary` is supported, got `{other}`"),
                ));
            }
            None => return Err(field_err(&src, "mode", "expected a string")),
        }
    }
    let image_path = yaml_path.parent().unwrap_or(Path::new("")).join(image);
    Ok(RosMapMeta {
        image: image_path,
        resolution,
        origin,
        negate,
        occupied_thresh,
        free_thresh,
    })
}

/// A decoded grey image, row 0 at the top; values scaled to 0..=255, `alpha` 0..=255.
struct Gray {
    width: usize,
    height: usize,
    pixels: Vec<(u8, u8)>,
}

fn decode_err(path: &Path, reason: impl Into<String>) -> GridError {
    GridError::ImageDecode {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// The header of a PGM: binary (P5) or not (P2), width, height, maxval and the offset of the
/// byte after the maxval token.
fn pgm_header(bytes: &[u8], path: &Path) -> Result<(bool, usize, usize, usize, usize)> {
    // Header tokens: magic, width, height, maxval, with `#` comments.
    let mut pos = 0usize;
    let mut tokens = Vec::new();
    while tokens.len() < 4 {
        while pos < bytes.len() && (bytes[pos].is_ascii_whitespace() || bytes[pos] == b'#') {
            if bytes[pos] == b'#' {
                while pos < bytes.len() && bytes[pos] != b'\n' {
                    pos += 1;
                }
            } else {
                pos += 1;
            }
        }
        let start = pos;
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() && pos - start < 32 {
            pos += 1;
        }
        if start == pos {
            return Err(decode_err(path, "truncated PGM header"));
        }
        tokens.push(String::from_utf8_lossy(&bytes[start..pos]).to_string());
    }
    let binary = match tokens[0].as_str() {
        "P5" => true,
        "P2" => false,
        m => return Err(decode_err(path, format!("not a PGM file (magic `{m}`)"))),
    };
    let parse = |s: &str, what: &str| {
        s.parse::<usize>()
            .map_err(|_| decode_err(path, format!("bad PGM {what} `{s}`")))
    };
    let width = parse(&tokens[1], "width")?;
    let height = parse(&tokens[2], "height")?;
    let maxval = parse(&tokens[3], "maxval")?;
    if width == 0 || height == 0 || maxval == 0 || maxval > 65535 {
        return Err(decode_err(path, "PGM size or maxval out of range"));
    }
    Ok((binary, width, height, maxval, pos))
}

fn decode_pgm(bytes: &[u8], path: &Path, max_pixels: usize) -> Result<Gray> {
    let (binary, width, height, maxval, mut pos) = pgm_header(bytes, path)?;
    if width.saturating_mul(height) > max_pixels {
        return Err(decode_err(
            path,
            format!("image of {width} x {height} pixels is too large"),
        ));
    }
    let n = width * height;
    let scale = |v: usize| ((v.min(maxval) * 255 + maxval / 2) / maxval) as u8;
    let mut pixels = Vec::with_capacity(n);
    if binary {
        pos += 1; // single whitespace after maxval
        let bpp = if maxval > 255 { 2 } else { 1 };
        let data = bytes.get(pos..).unwrap_or(&[]);
        if data.len() < n * bpp {
            return Err(decode_err(
                path,
                format!("PGM data truncated: {} of {} bytes", data.len(), n * bpp),
            ));
        }
        for i in 0..n {
            let v = if bpp == 1 {
                data[i] as usize
            } else {
                ((data[2 * i] as usize) << 8) | data[2 * i + 1] as usize
            };
            pixels.push((scale(v), 255));
        }
    } else {
        let text = std::str::from_utf8(&bytes[pos..])
            .map_err(|_| decode_err(path, "P2 data is not ASCII"))?;
        for tok in text.split_ascii_whitespace().take(n) {
            let v = tok
                .parse::<usize>()
                .map_err(|_| decode_err(path, format!("bad P2 sample `{tok}`")))?;
            pixels.push((scale(v), 255));
        }
        if pixels.len() < n {
            return Err(decode_err(path, "P2 data truncated"));
        }
    }
    Ok(Gray {
        width,
        height,
        pixels,
    })
}

fn decode_png(bytes: &[u8], path: &Path, max_pixels: usize) -> Result<Gray> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder
        .read_info()
        .map_err(|e| decode_err(path, e.to_string()))?;
    let (w, h) = {
        let info = reader.info();
        (info.width as usize, info.height as usize)
    };
    if w.saturating_mul(h) > max_pixels {
        return Err(decode_err(
            path,
            format!("image of {w} x {h} pixels is too large"),
        ));
    }
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| decode_err(path, "image too large"))?;
    let mut buf = vec![0u8; size];
    let frame = reader
        .next_frame(&mut buf)
        .map_err(|e| decode_err(path, e.to_string()))?;
    let ch = match frame.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => return Err(decode_err(path, "unexpanded palette image")),
    };
    let mut pixels = Vec::with_capacity(w * h);
    for y in 0..h {
        let row = &buf[y * frame.line_size..y * frame.line_size + w * ch];
        for x in 0..w {
            let p = &row[x * ch..(x + 1) * ch];
            let (g, a) = match ch {
                1 => (p[0], 255),
                2 => (p[0], p[1]),
                3 => (((p[0] as u16 + p[1] as u16 + p[2] as u16) / 3) as u8, 255),
                _ => (((p[0] as u16 + p[1] as u16 + p[2] as u16) / 3) as u8, p[3]),
            };
            pixels.push((g, a));
        }
    }
    Ok(Gray {
        width: w,
        height: h,
        pixels,
    })
}

/// The largest ROS map YAML file read (64 KiB; a real one is about 150 bytes).
pub const MAX_YAML_BYTES: u64 = 1 << 16;

/// The most pixels of a ROS map image decoded: 2^25 (about 5800 x 5800; a decoded pixel takes up
/// to 6 bytes), whatever the target resolution: the image is decoded whole before it is
/// resampled.
pub const MAX_IMAGE_PIXELS: usize = 1 << 25;

/// Width and height of a PNG or PGM image, from its header only.
fn image_dims(path: &Path) -> Result<(usize, usize)> {
    use std::io::Read;
    let meta = std::fs::metadata(path).map_err(|e| io_err(path, e))?;
    if !meta.is_file() {
        return Err(decode_err(path, "not a regular file"));
    }
    let mut head = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(1 << 16).read_to_end(&mut head))
        .map_err(|e| io_err(path, e))?;
    if head.starts_with(b"\x89PNG") {
        let f = std::fs::File::open(path).map_err(|e| io_err(path, e))?;
        let decoder = png::Decoder::new(std::io::BufReader::new(f));
        let reader = decoder
            .read_info()
            .map_err(|e| decode_err(path, e.to_string()))?;
        let info = reader.info();
        Ok((info.width as usize, info.height as usize))
    } else if head.starts_with(b"P5") || head.starts_with(b"P2") {
        let (_, w, h, _, _) = pgm_header(&head, path)?;
        Ok((w, h))
    } else {
        Err(decode_err(path, "neither a PNG nor a PGM (P2/P5) image"))
    }
}

/// Loads a ROS `map_server` map (YAML + PGM/PNG) and resamples it to `target_resolution` cells per
/// metre.
///
/// Pixels are classified as `map_server` does in `trinary` mode: `p = (255 - v) / 255` (or `v / 255`
/// with `negate`), occupied if `p > occupied_thresh`, free if `p < free_thresh`, unknown otherwise;
/// a fully transparent PNG pixel is unknown. The grid keeps the map's origin; a coarse cell is
/// occupied if any source pixel overlapping it is occupied, else unknown if any is unknown (or it
/// extends past the image), else free. Unknown cells are never enterable and not explorable.
pub fn load_ros_map(
    yaml_path: impl AsRef<Path>,
    target_resolution: f64,
    max_cells: usize,
) -> Result<OccupancyGrid> {
    let yaml_path = yaml_path.as_ref();
    let yaml_bytes = crate::error::read_regular_file(yaml_path, MAX_YAML_BYTES)?;
    let text = String::from_utf8(yaml_bytes).map_err(|_| {
        field_err(
            &yaml_path.display().to_string(),
            "<file>",
            "not UTF-8 text, so not a ROS map YAML file",
        )
    })?;
    let meta = parse_ros_map_yaml(&text, yaml_path)?;
    if !(target_resolution.is_finite() && target_resolution > 0.0) {
        return Err(crate::error::config_err(
            "target_resolution",
            format!("must be a positive number of cells per metre, got {target_resolution}"),
        ));
    }
    let src = yaml_path.display().to_string();
    // Errors about the image name the YAML that points to it.
    let image_err = |e: GridError| match e {
        GridError::ImageDecode { path, reason } => GridError::ImageDecode {
            path,
            reason: format!("{reason} (the `image` of {src})"),
        },
        other => field_err(&src, "image", other.to_string()),
    };
    // The dimensions first (from the header), so an oversized image is refused unread.
    let (img_w, img_h) = image_dims(&meta.image).map_err(image_err)?;
    // Source images may be finer than the target; allow them to be somewhat larger.
    let max_pixels = max_cells
        .saturating_mul(64)
        .clamp(1 << 20, MAX_IMAGE_PIXELS);
    // Target geometry.
    let k = meta.resolution * target_resolution; // target cells per source pixel
    let wf = (img_w as f64 * k - 1e-9).ceil().max(1.0);
    let hf = (img_h as f64 * k - 1e-9).ceil().max(1.0);
    if wf * hf > max_cells as f64 || wf.is_nan() || hf.is_nan() {
        return Err(GridError::TooLarge {
            source_name: src.clone(),
            width: wf,
            height: hf,
            max_cells,
        });
    }
    if img_w.saturating_mul(img_h) > max_pixels {
        return Err(image_err(decode_err(
            &meta.image,
            format!("image of {img_w} x {img_h} pixels is too large"),
        )));
    }
    // At most 8 bytes a pixel (RGBA 16 bits, or an ASCII P2 sample) plus headers.
    let limit = (img_w as u64 * img_h as u64).saturating_mul(8) + (1 << 20);
    let bytes = crate::error::read_regular_file(&meta.image, limit).map_err(image_err)?;
    let img = if bytes.starts_with(b"\x89PNG") {
        decode_png(&bytes, &meta.image, max_pixels)
    } else {
        decode_pgm(&bytes, &meta.image, max_pixels)
    }
    .map_err(image_err)?;
    let spec = GridSpec {
        width: wf as usize,
        height: hf as usize,
        resolution: target_resolution,
        origin: [meta.origin[0], meta.origin[1]],
    };
    let mut rank = vec![RANK_FREE; spec.len()];
    // Cells that extend past the image are unknown.
    let covered_w = img.width as f64 * k;
    let covered_h = img.height as f64 * k;
    for iy in 0..spec.height {
        for ix in 0..spec.width {
            if (ix + 1) as f64 > covered_w + 1e-9 || (iy + 1) as f64 > covered_h + 1e-9 {
                rank[iy * spec.width + ix] = RANK_UNKNOWN;
            }
        }
    }
    let range = |s: usize, n: usize| {
        let lo = ((s as f64 * k) + 1e-9).floor() as usize;
        let hi = (((s + 1) as f64 * k) - 1e-9).ceil() as usize;
        (lo.min(n - 1), hi.clamp(lo + 1, n))
    };
    let x_ranges: Vec<(usize, usize)> = (0..img.width).map(|sx| range(sx, spec.width)).collect();
    for row in 0..img.height {
        let sy = img.height - 1 - row; // image row 0 is the top
        let (ty0, ty1) = range(sy, spec.height);
        for (sx, &(tx0, tx1)) in x_ranges.iter().enumerate() {
            let (g, a) = img.pixels[row * img.width + sx];
            let p = if meta.negate {
                g as f64 / 255.0
            } else {
                (255.0 - g as f64) / 255.0
            };
            let r = if a == 0 {
                RANK_UNKNOWN
            } else if p > meta.occupied_thresh {
                RANK_OCCUPIED
            } else if p < meta.free_thresh {
                RANK_FREE
            } else {
                RANK_UNKNOWN
            };
            if r == RANK_FREE {
                continue;
            }
            for ty in ty0..ty1 {
                let base = ty * spec.width;
                for c in &mut rank[base + tx0..base + tx1] {
                    *c = (*c).max(r);
                }
            }
        }
    }
    let cells = rank
        .into_iter()
        .map(|r| match r {
            RANK_FREE => CellClass::Free.value(),
            RANK_UNKNOWN => CellClass::Unknown.value(),
            _ => CellClass::Occupied.value(),
        })
        .collect();
    Ok(OccupancyGrid { spec, cells })
}

/// Writes `grid` as a ROS map: `yaml_path` plus a P5 PGM beside it (same stem, `.pgm`), in the
/// `map_saver` convention (free 254, occupied 0, unknown 205; thresholds 0.65 / 0.196).
/// [`load_ros_map`] at the grid's resolution gives the same grid back.
pub fn save_ros_map(grid: &OccupancyGrid, yaml_path: impl AsRef<Path>) -> Result<()> {
    let yaml_path = yaml_path.as_ref();
    let spec = grid.spec;
    let stem = yaml_path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "map".to_string());
    let pgm_name = format!("{stem}.pgm");
    let pgm_path = yaml_path.parent().unwrap_or(Path::new("")).join(&pgm_name);
    let mut data = format!(
        "P5\n# appraise-gridworld map\n{} {}\n255\n",
        spec.width, spec.height
    )
    .into_bytes();
    data.reserve(spec.len());
    for iy in (0..spec.height).rev() {
        for ix in 0..spec.width {
            data.push(match grid.class(ix, iy) {
                CellClass::Free => 254,
                CellClass::Occupied => 0,
                CellClass::Unknown => 205,
            });
        }
    }
    std::fs::write(&pgm_path, data).map_err(|e| io_err(&pgm_path, e))?;
    let yaml = format!(
        "image: {pgm_name:?}\nresolution: {:?}\norigin: [{:?}, {:?}, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n",
        1.0 / spec.resolution,
        spec.origin[0],
        spec.origin[1]
    );
    std::fs::write(yaml_path, yaml).map_err(|e| io_err(yaml_path, e))
}
