//! The exact ground truth of a view (module docs of [`super`], step 6): camera-space SH27 and
//! irradiance at the fixed normals of the scene the frame shows, light edits, mirror, colour
//! cast and translation included, before exposure.
use glam::Vec3;

use super::prepared::{box_factor, IrradianceSource, PreparedPanorama};
use super::view::ViewParams;
use super::world::World;
use super::IRR_SRC_W;
use crate::panorama::Panorama;
use envlight::error::Error;
use envlight::sh::{self, ShCoefficients};

/// The ground truth of `params` without exposure (k = 1): camera-space SH and irradiance at
/// `normals` (camera space), light edits included.
pub fn ground_truth(
    prep: &PreparedPanorama,
    params: &ViewParams,
    normals: &[Vec3],
) -> Result<(ShCoefficients, Vec<[f32; 3]>), Error> {
    ground_truth_edited(prep, params, normals, &prep.active_edits(params), None)
}

/// [`ground_truth`] for the light edits `edits` (from [`PreparedPanorama::active_edits`]);
/// `edited` is the edited full-resolution panorama when the caller has it already (built here
/// when a translated view needs it).
pub(super) fn ground_truth_edited(
    prep: &PreparedPanorama,
    params: &ViewParams,
    normals: &[Vec3],
    edits: &[(usize, [f32; 3])],
    edited: Option<&Panorama>,
) -> Result<(ShCoefficients, Vec<[f32; 3]>), Error> {
    let q = params.rotation();
    let g = params.color_cast;
    if !params.translated() {
        let mut sw = prep.edited_sh_world(edits);
        if params.mirror {
            sw = sh::mirror_x(&sw);
        }
        let sh_cam = sh::rotate(&sw.scale_rgb(g), q.inverse());
        let edited_irr;
        let irr_src = if edits.is_empty() {
            &prep.irr
        } else {
            edited_irr = prep.edited_irradiance_source(edits);
            &edited_irr
        };
        let irr = normals
            .iter()
            .map(|n| {
                let mut nw = q * *n;
                if params.mirror {
                    nw.x = -nw.x;
                }
                let e = irr_src.irradiance(nw);
                [e[0] * g[0], e[1] * g[1], e[2] * g[2]]
            })
            .collect();
        return Ok((sh_cam, irr));
    }
    let (edited_full, edited_warp);
    let warp_src = if edits.is_empty() {
        &prep.warp_src
    } else {
        let full = match edited {
            Some(e) => e,
            None => {
                edited_full = prep.edited_panorama(edits);
                &*edited_full
            }
        };
        edited_warp = prep.edited_warp_src(full, edits);
        &edited_warp
    };
    let world = World {
        pano: warp_src,
        mirror: params.mirror,
        gains: g,
        translation: Vec3::from_array(params.translation),
    };
    let warped = world.to_equirect(warp_src.width)?;
    let sh_world = sh::project_equirect(&warped.data, warped.width, warped.height);
    let sh_cam = sh::rotate(&sh_world, q.inverse());
    let small = warped.downsample(box_factor(&warped, IRR_SRC_W))?;
    let src = IrradianceSource::new(&small);
    let irr = normals.iter().map(|n| src.irradiance(q * *n)).collect();
    Ok((sh_cam, irr))
}
