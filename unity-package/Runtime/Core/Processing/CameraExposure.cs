// The frame's relative exposure for envlight_frame.exposure (linear pixel value = scene radiance x
// exposure, any unit constant from frame to frame; 0 = unknown) from what a platform reports.
//
// AR Foundation's ARCameraFrameEventArgs carries exposureDuration (seconds; ARKit) and
// exposureOffset (ARKit; documented only as "used to scale scene lighting in post-processing").
// Neither is the whole exposure: the sensor gain (ISO), which auto-exposure changes as well, is not
// reported, and the offset's relation to pixel values is not documented. A wrong exposure is worse
// than none for the native world probe (it trusts the host's value, while without one it recovers
// the ratio between overlapping frames almost exactly from the pixels), so the duration is passed
// only when the app opts in (ARFoundationFrameSource.useExposureDuration: e.g. the gain is locked),
// and the offset is not used.
using System;

namespace EnvLight
{
    public static class CameraExposure
    {
        /// <summary>0 = unknown: the value envlight_frame.exposure takes when a source does not know it.</summary>
        public const float Unknown = 0f;

        /// <summary>A reported exposure duration (seconds) as a relative exposure: the duration when it is finite and positive, else 0.</summary>
        public static float FromExposureDuration(double? exposureDurationSeconds)
        {
            if (!exposureDurationSeconds.HasValue) return Unknown;
            double d = exposureDurationSeconds.Value;
            if (!(d > 0.0) || double.IsInfinity(d) || d > float.MaxValue) return Unknown;
            float f = (float)d;
            return f > 0f ? f : Unknown;
        }
    }
}
