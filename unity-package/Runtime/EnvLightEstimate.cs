using System;
using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight
{
    /// <summary>
    /// One lighting estimate, shaped like AR Foundation's ARLightEstimationData: every field is
    /// nullable and null means "not estimated". All values are in Unity world space, after
    /// smoothing, the intensity multiplier and the blend toward the authored lighting, i.e. exactly
    /// what <see cref="EnvLightManager"/> applied.
    /// </summary>
    public struct EnvLightEstimate : IEquatable<EnvLightEstimate>
    {
        /// <summary>
        /// Ambient lighting as Unity's SphericalHarmonicsL2 (what RenderSettings.ambientProbe got).
        /// When the main light is driven, the dominant light is removed from it (it is in the Light instead).
        /// </summary>
        public SphericalHarmonicsL2? ambientSphericalHarmonics { get; set; }

        /// <summary>Direction the main light TRAVELS (from the light into the scene), world space, unit length —
        /// the same convention as ARLightEstimationData.mainLightDirection: use Quaternion.LookRotation(mainLightDirection).</summary>
        public Vector3? mainLightDirection { get; set; }

        /// <summary>Main light colour, LINEAR, max component 1. Not what Light.color takes (sRGB): the manager
        /// converts when it drives the Light; to set a Light yourself use <see cref="EnvLightLightEstimation"/>'s notes or Color.gamma.</summary>
        public Color? mainLightColor { get; set; }

        /// <summary>Main light intensity in Unity's units, linear (irradiance / pi, times the multiplier).</summary>
        public float? mainLightIntensity { get; set; }

        /// <summary>Mean radiance of the environment (linear luminance of the SH band-0 term; 1 = the frame's full white).</summary>
        public float? averageBrightness { get; set; }

        /// <summary>Colour of the ambient light normalised to unit luminance (rgb), alpha = 1: multiply rendered colours by it to match the room's white balance.</summary>
        public Color? colorCorrection { get; set; }

        /// <summary>Capture time of the frame the estimate came from (seconds, the frame source's clock).</summary>
        public double? timestamp { get; set; }

        /// <summary>True when the native library used its classical estimator (no ONNX Runtime / model).</summary>
        public bool usedClassicalFallback { get; set; }

        /// <summary>Fraction of the sphere the native world probe has seen (0..1); null with the world probe off.</summary>
        public float? worldProbeCoverage { get; set; }

        /// <summary>Frames fused into the native world probe since it last (re)started (after a reset, or a change
        /// of scene it detected); null with the world probe off.</summary>
        public long? worldProbeFramesFused { get; set; }

        public bool Equals(EnvLightEstimate o)
        {
            return ambientSphericalHarmonics.Equals(o.ambientSphericalHarmonics) && mainLightDirection.Equals(o.mainLightDirection)
                && mainLightColor.Equals(o.mainLightColor) && mainLightIntensity.Equals(o.mainLightIntensity)
                && averageBrightness.Equals(o.averageBrightness) && colorCorrection.Equals(o.colorCorrection)
                && timestamp.Equals(o.timestamp) && usedClassicalFallback == o.usedClassicalFallback
                && worldProbeCoverage.Equals(o.worldProbeCoverage) && worldProbeFramesFused.Equals(o.worldProbeFramesFused);
        }

        public override bool Equals(object obj) { return obj is EnvLightEstimate && Equals((EnvLightEstimate)obj); }

        public override int GetHashCode()
        {
            unchecked
            {
                int h = ambientSphericalHarmonics.GetHashCode();
                h = h * 486187739 + mainLightDirection.GetHashCode();
                h = h * 486187739 + mainLightColor.GetHashCode();
                h = h * 486187739 + timestamp.GetHashCode();
                return h;
            }
        }
    }

    /// <summary>Arguments of <see cref="EnvLightManager.estimateUpdated"/>.</summary>
    public struct EnvLightEstimateEventArgs
    {
        public EnvLightEstimate estimate { get; set; }
        /// <summary>Native processing time of this estimate on the worker thread (ms).</summary>
        public double processingMilliseconds { get; set; }
    }
}
