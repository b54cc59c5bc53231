using UnityEngine;

namespace EnvLight
{
    // Applying results (global and per-renderer) and planning per-renderer crops.
    public partial class EnvLightManager
    {
        int m_NextTarget;
        readonly float[] m_Vec = new float[LightingComposer.VectorLength];
        readonly float[] m_TargetSh = new float[27];
        readonly float[] m_LightLinear = new float[3];
        readonly float[] m_LightColor = new float[3];
        readonly float[] m_Corners = new float[24];
        UnityEngine.Rendering.SphericalHarmonicsL2 m_Probe;

        void HandleOutput(EstimationOutput o)
        {
            if (o.Tag == 0) lastProcessingMilliseconds = o.ProcessingMilliseconds;
            if (!o.Succeeded)
            {
                if (o.Fatal)
                {
                    m_Fatal = true;
                    status = "failed: " + o.Error;
                    LogOnce("fatal", "EnvLight: " + o.Error + " Lighting estimation is off; the authored lighting is kept.", LogType.Error);
                }
                else if (!m_Logged.Contains("status:" + o.Status))
                {
                    LogOnce("status:" + o.Status, "EnvLight: estimate failed: " + o.Error + " (logged once; the last good lighting is kept)", LogType.Warning);
                }
                return;
            }
            if (o.UsedFallback && !isUsingClassicalFallback)
            {
                isUsingClassicalFallback = true;
                LogOnce("fallback", "EnvLight: ONNX Runtime or the model could not be loaded (ONNX Runtime: "
                    + (m_RuntimePath ?? "next to the envlight library") + (m_RuntimeHint != null ? "; " + m_RuntimeHint : "")
                    + "); using the classical (model-free) estimator. Every estimate says so (EnvLightEstimate.usedClassicalFallback).", LogType.Warning);
            }
            // The driven Light already carries the dominant light: everything else gets the remainder.
            bool driveLight = m_MainLight != null;

            if (o.Tag != 0)
            {
                for (int i = 0; i < s_Targets.Count; i++)
                {
                    var t = s_Targets[i];
                    if (t == null || t.jobTag != o.Tag) continue;
                    LightingComposer.TargetSh(o, driveLight, m_IntensityMultiplier, m_Lighting.authoredProbe, m_AuthoredBlend, m_TargetSh);
                    t.ApplyEstimate(m_TargetSh);   // held still by the stream's native hysteresis
                }
                return;
            }

            using (EnvLightProfiling.Apply.Auto())
            {
                System.Array.Copy(driveLight ? o.UnityAmbientWorld : o.UnityShWorld, 0, m_Vec, 0, 27);
                System.Array.Copy(o.LightColor, 0, m_Vec, LightingComposer.ColorOffset, 3);
                System.Array.Copy(o.LightDirectionWorld, 0, m_Vec, LightingComposer.DirectionOffset, 3);
                // No C# hysteresis: the native one (EstimatorOptions.HysteresisEnter/Exit) holds the world SH,
                // and the main light and ambient are extracted from the held SH, so all of m_Vec holds with it.

                // (Re)capture the authored ambient right before it is first written (again): after Apply Ambient
                // was off, the app may have changed it, and a later restore must give back what it had then.
                if (m_ApplyAmbient && !m_Lighting.ambientApplied) m_Lighting.CaptureAmbient();
                LightingComposer.ComposeInto(m_Vec, m_IntensityMultiplier, m_Lighting.authoredProbe, m_AuthoredBlend, m_Composed);
                UnityShConversion.Fill(ref m_Probe, m_Composed.AmbientUnitySh);
                if (m_ApplyAmbient) m_Lighting.ApplyAmbient(m_Probe);
                else m_Lighting.RestoreAmbient();

                worldProbeCoverage = o.Coverage;
                worldProbeFramesFused = o.FramesFused;
                var estimate = new EnvLightEstimate
                {
                    ambientSphericalHarmonics = m_Probe,
                    timestamp = o.Timestamp,
                    usedClassicalFallback = o.UsedFallback,
                    averageBrightness = m_Composed.AverageBrightness,
                    worldProbeCoverage = o.Coverage,
                    worldProbeFramesFused = o.FramesFused,
                };
                if (m_Composed.HasColorCorrection)
                    estimate.colorCorrection = new Color(m_Composed.ColorCorrection[0], m_Composed.ColorCorrection[1], m_Composed.ColorCorrection[2], 1f);
                if (m_Composed.HasMainLight)
                {
                    var d = m_Composed.MainLightTravelDirection;
                    var travel = new Vector3(d[0], d[1], d[2]);
                    estimate.mainLightDirection = travel;
                    estimate.mainLightColor = new Color(m_Composed.MainLightColor[0], m_Composed.MainLightColor[1], m_Composed.MainLightColor[2], 1f);
                    estimate.mainLightIntensity = m_Composed.MainLightIntensity;
                    if (driveLight) ApplyMainLight(travel);
                }
                currentEstimate = estimate;
                ApplyReflections(o);
                m_Rate.Record(Time.realtimeSinceStartupAsDouble);
                status = isUsingClassicalFallback ? "running (classical fallback)" : "running";
                var handler = estimateUpdated;
                if (handler != null) handler(new EnvLightEstimateEventArgs { estimate = estimate, processingMilliseconds = o.ProcessingMilliseconds });
            }
        }

        /// <summary>Light.color is sRGB and its intensity may be applied in gamma space: encode the linear estimate for this project.</summary>
        void ApplyMainLight(Vector3 travel)
        {
            var rot = Quaternion.LookRotation(travel);
            if (m_AuthoredBlend > 0f) rot = Quaternion.Slerp(rot, m_Lighting.authoredLightRotation, m_AuthoredBlend);
            var mode = LightEncoding.ModeFor(QualitySettings.activeColorSpace == ColorSpace.Linear, UnityEngine.Rendering.GraphicsSettings.lightsUseLinearIntensity);
            float intensity;
            LightingComposer.UnityMainLight(m_Composed, m_Lighting.authoredLightColor, m_Lighting.authoredLightIntensity, m_AuthoredBlend, mode, m_LightLinear, m_LightColor, out intensity);
            m_Lighting.ApplyLight(rot, new Color(m_LightColor[0], m_LightColor[1], m_LightColor[2], 1f), intensity);
        }

        // ---------------------------------------------------------------- per-renderer crops

        /// <summary>
        /// The estimator configuration of a target's stream: its own half-life, the crop field of view, the
        /// manager's hysteresis, and NO world probe. The probe fuses pixels as views of the room along their
        /// directions from the camera and treats the room as distant; a target's crops are meant to give the
        /// lighting AT the object (spatially varying, from the local context the CNN sees), so fusing them would
        /// converge every target to the same room probe as seen from the camera (which the global stream already
        /// is). Crops also only approximate the probe's pinhole assumption (their actual width can differ from
        /// the crop field of view, logged as "cropfov"). Each target's frames are estimated alone.
        /// </summary>
        EstimatorOptions TargetOptions(int tag)
        {
            for (int i = 0; i < s_Targets.Count; i++)
            {
                var t = s_Targets[i];
                if (t == null || t.jobTag != tag) continue;
                var main = CurrentOptions();
                var o = t.streamOptions;
                if (o == null || o.SmoothingHalfLifeSeconds != t.halfLifeSeconds || o.HorizontalFovDegrees != m_CropFieldOfView
                    || o.ModelPath != main.ModelPath || o.Method != main.Method
                    || o.HysteresisEnter != main.HysteresisEnter || o.HysteresisExit != main.HysteresisExit)
                {
                    o = main.Clone();
                    o.SmoothingHalfLifeSeconds = t.halfLifeSeconds;
                    o.HorizontalFovDegrees = m_CropFieldOfView;
                    o.WorldProbe = false;
                    t.streamOptions = o;
                }
                return o;
            }
            return null;
        }

        /// <summary>
        /// Picks one target (round robin) that the FRAME's camera sees and requests a crop of the frame around
        /// it, planned with the frame's own pose and intrinsics (the passthrough camera's on Quest, not the
        /// scene camera's) and sized to the crop field of view the target's estimator assumes.
        /// </summary>
        void MaybeRequestTargetCrop(Texture texture, EnvLightFrameInfo info)
        {
            if (s_Targets.Count == 0 || !m_TargetBudget.IsDue(Time.realtimeSinceStartupAsDouble)) return;
            if (info.clockwiseRotationDegrees % 360 != 0)
            {
                LogOnce("croprot", "EnvLight: per-renderer crops need an upright frame source (videoRotationAngle 0); skipped.", LogType.Warning);
                return;
            }
            Quaternion camRot = CameraRotation(info);
            if (info.rotationOffset.HasValue) camRot = camRot * info.rotationOffset.Value;
            Vector3 camPos;
            if (info.cameraPosition.HasValue) camPos = info.cameraPosition.Value;
            else if (captureCamera != null) camPos = captureCamera.transform.position;
            else return;
            float aspect = texture.height > 0 ? (float)texture.width / texture.height : 1f;
            var model = info.intrinsics.HasValue ? info.intrinsics.Value.ToPinhole()
                : PinholeModel.FromHorizontalFov(Mathf.Clamp(m_HorizontalFieldOfView, 5f, 170f), aspect);
            var toCamera = Quaternion.Inverse(camRot);
            for (int n = 0; n < s_Targets.Count; n++)
            {
                var t = s_Targets[(m_NextTarget + n) % s_Targets.Count];
                if (t == null || !t.isActiveAndEnabled || t.targetRenderer == null || m_Worker.IsBusy(t.jobTag)) continue;
                var b = t.targetRenderer.bounds;
                for (int i = 0; i < 8; i++)
                {
                    var corner = b.center + Vector3.Scale(b.extents, new Vector3((i & 1) != 0 ? 1 : -1, (i & 2) != 0 ? 1 : -1, (i & 4) != 0 ? 1 : -1));
                    var p = toCamera * (corner - camPos);
                    m_Corners[3 * i] = p.x; m_Corners[3 * i + 1] = p.y; m_Corners[3 * i + 2] = p.z;
                }
                CropPlan plan;
                if (!CropPlanner.Plan(m_Corners, 8, model, aspect, 4f / 3f, m_CropFieldOfView, t.cropMargin, out plan)) continue;
                m_NextTarget = (m_NextTarget + n + 1) % s_Targets.Count;
                m_TargetBudget.Consume(Time.realtimeSinceStartupAsDouble);
                var uv = new Rect(plan.X, plan.Y, plan.Width, plan.Height);
                // The plan is in the camera's (unmirrored) view; a mirrored texture holds that region mirrored.
                if (info.flipHorizontally) uv.x = 1f - uv.x - uv.width;
                if (info.flipVertically) uv.y = 1f - uv.y - uv.height;
                var ctx = new FrameContext
                {
                    tag = t.jobTag,
                    rotation = CapturePose.CropToWorld(camRot, new Vector3(plan.DirX, plan.DirY, plan.DirZ)),
                    timestamp = info.timestamp,
                    exposure = SanitizedExposure(info.exposure),
                };
                if (Mathf.Abs(plan.HorizontalFovDegrees - m_CropFieldOfView) > 0.5f * m_CropFieldOfView)
                    LogOnce("cropfov", "EnvLight: a probe target is larger in the frame than the Crop Field Of View; its crop is " + plan.HorizontalFovDegrees.ToString("F0") + " degrees wide (estimated as " + m_CropFieldOfView.ToString("F0") + ").", LogType.Log);
                m_Downscaler.Request(texture, uv, info.flipHorizontally, info.flipVertically, Mathf.Max(16, m_TargetReadbackMaxSide), ctx, this);
                return;
            }
        }
    }
}
