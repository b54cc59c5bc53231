//! The JSON sidecar of a procedural panorama: the scene's parameters and its emitters'
//! positions, colours and power, as written next to the `.hdr`.
use serde::Serialize;

use super::indoor::{EmitterKind, IndoorScene, RoomShape, Shape, SolidRole};
use super::outdoor::OutdoorScene;

#[derive(Serialize)]
pub(super) struct DaylightInfo {
    source: String,
    yaw_deg: f32,
    horizontal_lux: f32,
    sun_dir: [f32; 3],
    sun_illuminance: [f32; 3],
}

#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub(super) enum SceneInfo {
    Indoor {
        shape: RoomShape,
        room_min: [f32; 3],
        room_max: [f32; 3],
        camera: [f32; 3],
        floor: String,
        furniture: Vec<[[f32; 3]; 2]>,
        emitters: Vec<EmitterInfo>,
        windows: Vec<WindowInfo>,
        daylight: Option<DaylightInfo>,
        patches: usize,
        bounces_run: usize,
    },
    Outdoor(Box<OutdoorScene>),
}

#[derive(Serialize)]
pub(super) struct EmitterInfo {
    kind: EmitterKind,
    /// Centre of the emitting surface (m).
    position: [f32; 3],
    /// Sphere: [radius, 0]; rectangle: its two side lengths.
    size: [f32; 2],
    /// Emitting-surface normal (rectangles) or [0, 0, 0] (isotropic spheres).
    normal: [f32; 3],
    colour: [f32; 3],
    kelvin: f32,
    flux_lm: f32,
    /// Radiance of the emitting surface (cd/m² × colour).
    radiance: [f32; 3],
}

#[derive(Serialize)]
pub(super) struct WindowInfo {
    door: bool,
    centre: [f32; 3],
    normal: [f32; 3],
    size: [f32; 2],
}

#[derive(Serialize)]
pub(super) struct Sidecar {
    pub(super) generator: &'static str,
    pub(super) seed: u64,
    pub(super) index: usize,
    pub(super) file: String,
    pub(super) width: usize,
    pub(super) height: usize,
    pub(super) units: &'static str,
    pub(super) scene: SceneInfo,
    pub(super) seconds: f64,
}

pub(super) fn indoor_info(s: &IndoorScene, floor: String, bounces_run: usize) -> SceneInfo {
    let emitters = s
        .emitters
        .iter()
        .map(|e| {
            let (position, size, normal) = match &e.shape {
                Shape::Sphere { centre, radius } => (*centre, [*radius, 0.0], [0.0; 3]),
                Shape::Rect { face, rect } => {
                    let f = &s.faces[*face];
                    let c =
                        s.face_point(*face, 0.5 * (rect.lo[0] + rect.hi[0]), 0.5 * (rect.lo[1] + rect.hi[1]));
                    (c.to_array(), [rect.hi[0] - rect.lo[0], rect.hi[1] - rect.lo[1]], f.normal().to_array())
                }
            };
            EmitterInfo {
                kind: e.kind,
                position,
                size,
                normal,
                colour: e.colour,
                kelvin: e.kelvin,
                flux_lm: e.flux_lm,
                radiance: e.radiance(),
            }
        })
        .collect();
    let windows = s
        .windows
        .iter()
        .map(|w| {
            let f = &s.faces[w.face];
            let c = s.face_point(
                w.face,
                0.5 * (w.rect.lo[0] + w.rect.hi[0]),
                0.5 * (w.rect.lo[1] + w.rect.hi[1]),
            );
            WindowInfo {
                door: w.door,
                centre: c.to_array(),
                normal: f.normal().to_array(),
                size: [w.rect.hi[0] - w.rect.lo[0], w.rect.hi[1] - w.rect.lo[1]],
            }
        })
        .collect();
    SceneInfo::Indoor {
        shape: s.shape,
        room_min: s.room.min.to_array(),
        room_max: s.room.max.to_array(),
        camera: s.camera.to_array(),
        floor,
        furniture: s
            .solids
            .iter()
            .filter(|o| o.role == SolidRole::Furniture)
            .map(|o| [o.aabb.min.to_array(), o.aabb.max.to_array()])
            .collect(),
        emitters,
        windows,
        daylight: s.daylight.as_ref().map(|d| DaylightInfo {
            source: d.source.clone(),
            yaw_deg: d.yaw.to_degrees(),
            horizontal_lux: d.horizontal_lux,
            sun_dir: d.sun_dir.to_array(),
            sun_illuminance: d.sun_illuminance,
        }),
        patches: s.patch_count(),
        bounces_run,
    }
}
