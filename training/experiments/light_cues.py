"""Two cues to the light behind the clip that issue #23 lists, measured on the HDR panoramas
themselves, before any probe code is written for them (docs/clipped-light-experiments.md):

* **What lit surfaces imply.** Energy conservation bounds the light from above by what the
  surfaces below reflect: for a Lambertian floor of albedo rho, E_down = rho * E_up, where
  E_up / E_down are the irradiances on an up- / down-facing plane. The cue can only flag an
  estimate that is too dark if the true ratio E_down / E_up is narrow and the turns that are too
  dark show an estimated ratio outside it. This prints the true ratio's spread over the panoramas.
* **A parametric sun fitted to the sky.** Preetham et al.'s clear sky (the formulas of
  lab/src/synth/sky.rs, which renders the synthetic training skies) ties the sun's direct
  illuminance to the sky's luminance for a turbidity and sun elevation. Here the sun's
  direction is taken from the truth (an oracle: a probe would have to find it inside a clipped
  region), the turbidity and the zenith luminance are fitted to the sky pixels a typical auto
  exposure leaves unclipped, and the predicted sun illuminance is compared with the panorama's.

    python -m training.experiments.light_cues --panoramas ../shared/hdri
"""
import argparse
import json
import os

import numpy as np

from examples.make_example import read_rgbe

LUMA = np.array([0.2126, 0.7152, 0.0722])
# A view's mid-grey at 0.18 puts white (1.0) at 5.5x its median: the clip level of auto exposure.
CLIP_OVER_MEDIAN = 5.5
# A source is the sun (or a lamp of a night sky) above this many times the sky's median.
SOURCE_OVER_SKY = 200.0


def directions(h, w):
    """Unit directions (SH contract axes: +y up, centre column +z, longitude toward +x), the
    latitude and each pixel's solid angle."""
    lat = np.pi / 2 - (np.arange(h) + 0.5) / h * np.pi
    lon = ((np.arange(w) + 0.5) / w - 0.5) * 2 * np.pi
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    d = np.stack([np.cos(la) * np.sin(lo), np.sin(la), np.cos(la) * np.cos(lo)], -1)
    return d, la, (np.pi / h) * (2 * np.pi / w) * np.cos(la)


def perez_luminance(t):
    """Preetham's Perez coefficients A..E for luminance at turbidity t."""
    return [0.1787 * t - 1.4630, -0.3554 * t + 0.4275, -0.0227 * t + 5.3251, 0.1206 * t - 2.5771, -0.0670 * t + 0.3703]


def perez(c, cos_theta, gamma):
    a, b, cc, d, e = c
    return (1 + a * np.exp(b / np.maximum(cos_theta, 0.01))) * (1 + cc * np.exp(d * gamma) + e * np.cos(gamma) ** 2)


def zenith_luminance(t, theta_s):
    """Preetham's zenith luminance, cd/m^2."""
    chi = (4 / 9 - t / 120) * (np.pi - 2 * theta_s)
    return max((4.0453 * t - 4.9710) * np.tan(chi) - 0.2155 * t + 2.4192, 0.0) * 1000


def sun_illuminance(elevation, t):
    """Direct normal illuminance of the sun (lux, luminance-weighted), as lab/src/synth/sky.rs."""
    z = np.pi / 2 - max(elevation, 0.0)
    m = 1 / (np.cos(z) + 0.50572 * (96.07995 - np.degrees(z)) ** -1.6364)
    beta = max(0.04608 * t - 0.04586, 0.0)
    out = 0.0
    for weight, lam in zip(LUMA, (0.65, 0.55, 0.45)):
        l2 = lam * lam
        tau_r = 0.008569 / (l2 * l2) * (1 + 0.0113 / l2 + 0.00013 / (l2 * l2))
        out += weight * 128000 * np.exp(-m * (tau_r + beta * lam ** -1.3))
    return out


def measure(img):
    lum = img.astype(np.float64) @ LUMA
    h, w = lum.shape
    d, lat, sa = directions(h, w)
    up = lat > 0
    e_up = (lum * sa * np.maximum(d[..., 1], 0)).sum()
    e_down = (lum * sa * np.maximum(-d[..., 1], 0)).sum()
    row = {"down_over_up": e_down / e_up}
    sky_median = np.median(lum[up])
    source = up & (lum > max(np.quantile(lum[up], 0.99) * 10, sky_median * SOURCE_OVER_SKY))
    e_source = (lum * sa)[source].sum()
    if not source.any() or e_source < 0.05 * (lum * sa)[up].sum():
        return row
    s = (d[source] * (lum * sa)[source][:, None]).sum(0)
    s /= np.linalg.norm(s)
    theta_s = np.arccos(np.clip(s[1], -1, 1))
    clip = CLIP_OVER_MEDIAN * np.median(lum[np.abs(lat) < np.radians(30)])
    # Sky pixels a typical exposure leaves unclipped: above 8 deg, bluish, brighter than half the
    # upper hemisphere's median (not trees or roofs).
    sky = up & (lat > np.radians(8)) & (lum < clip) & (img[..., 2] >= img[..., 0]) & (lum > 0.5 * sky_median)
    if sky.sum() < 200:
        return row
    cos_t, gamma = d[..., 1][sky], np.arccos(np.clip(d[sky] @ s, -1, 1))
    best = None
    for t in np.linspace(1.8, 10, 42):
        c = perez_luminance(t)
        resid = np.log(lum[sky]) - (np.log(np.maximum(perez(c, cos_t, gamma), 1e-9)) - np.log(perez(c, 1.0, theta_s)))
        k = np.median(resid)
        cost = np.median(np.abs(resid - k))
        if best is None or cost < best[0]:
            best = (cost, t, np.exp(k))
    cost, t, zenith = best
    predicted = sun_illuminance(np.pi / 2 - theta_s, t) * zenith / zenith_luminance(t, theta_s)
    row.update(elevation_deg=float(90 - np.degrees(theta_s)), turbidity=float(t), fit_mad=float(cost),
               ln_predicted_over_true=float(np.log(predicted / e_source)))
    return row


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--panoramas", default=os.path.join("..", "shared", "hdri"))
    p.add_argument("--json", help="also write every panorama's figures here")
    a = p.parse_args(argv)
    manifest = json.load(open(os.path.join(a.panoramas, "manifest.json")))
    rows = {}
    for f in manifest["files"]:
        rows[f["file"]] = dict(measure(read_rgbe(os.path.join(a.panoramas, f["file"]))), indoor=bool(f["indoor"]))
    ratio = np.array([r["down_over_up"] for r in rows.values()])
    indoor = np.array([r["indoor"] for r in rows.values()])
    print("E_down / E_up of the truth (5th, 20th, 50th, 80th, 95th percentiles):")
    for name, m in (("all", np.ones_like(indoor)), ("indoor", indoor), ("outdoor", ~indoor)):
        print(f"  {name:8s} n={m.sum():3d} " + " ".join(f"{q:.3f}" for q in np.quantile(ratio[m], [0.05, 0.2, 0.5, 0.8, 0.95])))
    sun = {k: r for k, r in rows.items() if "ln_predicted_over_true" in r and not r["indoor"]}
    e = np.array([r["ln_predicted_over_true"] for r in sun.values()])
    print(f"Preetham sun from the unclipped sky (true direction), {len(e)} outdoor panoramas with a source "
          f"over {SOURCE_OVER_SKY:.0f}x the sky: ln(predicted / true) median {np.median(e):+.2f}, "
          f"median |.| {np.median(np.abs(e)):.2f}, sd {e.std():.2f}; after removing the median bias, "
          f"median |.| {np.median(np.abs(e - np.median(e))):.2f}")
    for k, r in sorted(sun.items()):
        print(f"  {k:40s} elevation {r['elevation_deg']:5.1f} T {r['turbidity']:4.1f} ln {r['ln_predicted_over_true']:+.2f}")
    if a.json:
        json.dump(rows, open(a.json, "w"), indent=1)


if __name__ == "__main__":
    main()
