// Per-renderer crops (Marques et al. 2021, Sec. 5.3) planned with the camera model of the FRAME,
// not of the scene camera: on Quest the passthrough camera sits elsewhere on the headset than the
// eyes and has its own intrinsics, so projecting a target with the scene camera picks the wrong
// pixels. Pure C#; the Unity layer transforms the target's bounds into the frame camera's space.
//
// Viewport convention (as Unity's and MRUK's WorldToViewportPoint): u right, v UP, the frame is
// [0,1]^2, bottom-left origin. Camera space: +x right, +y up, +z forward (the SH contract axes).
// Pinhole: u = Fu * x/z + Cu, v = Fv * y/z + Cv  (F in frame widths/heights per unit tangent).
//
// A crop is estimated as if it were a small centred camera looking along the ray through its
// centre, with a horizontal field of view of 2 atan(w / (2 Fu)) for a crop w viewport-units wide.
// The crops are sized to a FIXED horizontal field of view (the crop estimator's hfov_deg), so the
// classical estimator's geometry is right for every crop; a target wider than that gets a wider
// crop and CropPlan.HorizontalFovDegrees says by how much the assumption is off.
using System;

namespace EnvLight
{
    public struct PinholeModel
    {
        public float Fu, Fv, Cu, Cv;

        public PinholeModel(float fu, float fv, float cu, float cv) { Fu = fu; Fv = fv; Cu = cu; Cv = cv; }

        /// <summary>A centred pinhole with the given horizontal field of view and frame aspect (width / height), square pixels.</summary>
        public static PinholeModel FromHorizontalFov(float hfovDegrees, float aspect)
        {
            if (!(hfovDegrees > 0f && hfovDegrees < 180f)) throw new ArgumentOutOfRangeException("hfovDegrees");
            if (!(aspect > 0f)) throw new ArgumentOutOfRangeException("aspect");
            float fu = 0.5f / (float)Math.Tan(hfovDegrees * Math.PI / 360.0);
            return new PinholeModel(fu, fu * aspect, 0.5f, 0.5f);
        }

        /// <summary>From pixel intrinsics with the principal point measured from the BOTTOM-left (MRUK convention) in a frame of width x height pixels.</summary>
        public static PinholeModel FromPixels(float fx, float fy, float cxFromLeft, float cyFromBottom, float width, float height)
        {
            if (!(width > 0f) || !(height > 0f) || !(fx > 0f) || !(fy > 0f)) throw new ArgumentException("intrinsics must be positive");
            return new PinholeModel(fx / width, fy / height, cxFromLeft / width, cyFromBottom / height);
        }

        public float HorizontalFovDegrees { get { return (float)(2.0 * Math.Atan(0.5 / Fu) * 180.0 / Math.PI); } }

        public bool IsValid { get { return Fu > 0f && Fv > 0f && !float.IsInfinity(Fu) && !float.IsInfinity(Fv) && !float.IsNaN(Cu) && !float.IsNaN(Cv); } }

        /// <summary>Viewport point of a camera-space point; false when it is not in front of the camera.</summary>
        public bool Project(float x, float y, float z, out float u, out float v)
        {
            u = v = 0f;
            if (!(z > 1e-6f)) return false;
            u = Fu * x / z + Cu;
            v = Fv * y / z + Cv;
            return true;
        }

        /// <summary>Unit camera-space direction through a viewport point.</summary>
        public void Unproject(float u, float v, float[] dir)
        {
            double x = (u - Cu) / Fu, y = (v - Cv) / Fv, n = Math.Sqrt(x * x + y * y + 1.0);
            dir[0] = (float)(x / n); dir[1] = (float)(y / n); dir[2] = (float)(1.0 / n);
        }
    }

    public struct CropPlan
    {
        /// <summary>Crop in viewport units (bottom-left origin).</summary>
        public float X, Y, Width, Height;
        /// <summary>Unit camera-space direction through the crop centre: the crop's own view axis.</summary>
        public float DirX, DirY, DirZ;
        /// <summary>The crop's horizontal field of view (degrees) under the centred-pinhole approximation.</summary>
        public float HorizontalFovDegrees;
    }

    public static class CropPlanner
    {
        /// <summary>
        /// Plans the crop around camera-space points (e.g. the 8 corners of a renderer's bounds).
        /// The crop is <paramref name="cropHfovDegrees"/> wide (or the points' extent times
        /// <paramref name="margin"/>, when larger) and <paramref name="cropPixelAspect"/> (width / height in
        /// pixels) in shape; it is shifted to stay inside the frame (whose pixel aspect is
        /// <paramref name="frameAspect"/>). False when a point is behind the camera or all lie outside the frame.
        /// </summary>
        public static bool Plan(float[] cameraSpacePoints, int pointCount, PinholeModel model, float frameAspect,
            float cropPixelAspect, float cropHfovDegrees, float margin, out CropPlan plan)
        {
            plan = new CropPlan();
            if (cameraSpacePoints == null || pointCount <= 0 || cameraSpacePoints.Length < pointCount * 3) throw new ArgumentException("cameraSpacePoints");
            if (!model.IsValid || !(frameAspect > 0f) || !(cropPixelAspect > 0f)) return false;
            float umin = float.MaxValue, vmin = float.MaxValue, umax = float.MinValue, vmax = float.MinValue;
            for (int i = 0; i < pointCount; i++)
            {
                float u, v;
                if (!model.Project(cameraSpacePoints[3 * i], cameraSpacePoints[3 * i + 1], cameraSpacePoints[3 * i + 2], out u, out v)) return false;
                umin = Math.Min(umin, u); umax = Math.Max(umax, u);
                vmin = Math.Min(vmin, v); vmax = Math.Max(vmax, v);
            }
            if (umax < 0f || umin > 1f || vmax < 0f || vmin > 1f) return false;

            // Width from the fixed crop FOV: w = 2 Fu tan(hfov/2); at least the target's extent x margin.
            float wanted = 2f * model.Fu * (float)Math.Tan(Math.Max(1.0, Math.Min(170.0, cropHfovDegrees)) * Math.PI / 360.0);
            float m = Math.Max(1f, margin);
            float w = Math.Max(wanted, (umax - umin) * m);
            // viewport height for the pixel aspect: (w W) / (h H) = cropPixelAspect, W / H = frameAspect
            float k = frameAspect / cropPixelAspect;
            float h = Math.Max(w * k, (vmax - vmin) * m);
            w = Math.Max(w, h / k);
            if (w > 1f) { w = 1f; h = Math.Min(h, k); }
            if (h > 1f) { h = 1f; w = Math.Min(w, 1f / k); }
            w = Math.Min(1f, w); h = Math.Min(1f, h);
            float cu = (umin + umax) * 0.5f, cv = (vmin + vmax) * 0.5f;
            float x0 = Math.Min(Math.Max(cu - w * 0.5f, 0f), 1f - w);
            float y0 = Math.Min(Math.Max(cv - h * 0.5f, 0f), 1f - h);
            plan.X = x0; plan.Y = y0; plan.Width = w; plan.Height = h;
            var d = new float[3];
            model.Unproject(x0 + w * 0.5f, y0 + h * 0.5f, d);
            plan.DirX = d[0]; plan.DirY = d[1]; plan.DirZ = d[2];
            plan.HorizontalFovDegrees = (float)(2.0 * Math.Atan(w / (2.0 * model.Fu)) * 180.0 / Math.PI);
            return true;
        }
    }
}
