using UnityEditor;
using UnityEngine;

namespace EnvLight.Editor
{
    /// <summary>Inspector for EnvLightManager: the settings, then (in Play mode) the live estimate as a shaded preview sphere and its 27 numbers.</summary>
    [CustomEditor(typeof(EnvLightManager))]
    public class EnvLightManagerEditor : UnityEditor.Editor
    {
        const int PreviewSize = 96;
        static readonly string[] s_Basis = { "1", "y", "z", "x", "xy", "yz", "3z\u00b2-1", "xz", "x\u00b2-y\u00b2" };
        Texture2D m_Preview;
        float[] m_PreviewSh;
        bool m_ShowNumbers = true;

        public override bool RequiresConstantRepaint() { return Application.isPlaying; }

        void OnDisable()
        {
            if (m_Preview != null) DestroyImmediate(m_Preview);
        }

        public override void OnInspectorGUI()
        {
            serializedObject.Update();
            DrawDefaultInspector();
            var manager = (EnvLightManager)target;
            if (manager.frameSource == null && serializedObject.FindProperty("m_FrameSource").objectReferenceValue != null)
                EditorGUILayout.HelpBox("The assigned frame source does not implement IEnvLightFrameSource.", MessageType.Error);

            EditorGUILayout.Space();
            EditorGUILayout.LabelField("Live estimate", EditorStyles.boldLabel);
            if (!Application.isPlaying)
            {
                EditorGUILayout.HelpBox("Enter Play mode to see the live estimate.", MessageType.Info);
                return;
            }
            EditorGUILayout.LabelField("Status", manager.status ?? "-");
            EditorGUILayout.LabelField("Native time", manager.lastProcessingMilliseconds.ToString("F2") + " ms");
            EditorGUILayout.LabelField("Dropped frames", manager.droppedFrames.ToString());
            EditorGUILayout.LabelField("Estimates / s", manager.measuredEstimatesPerSecond.ToString("F1"));
            EditorGUILayout.LabelField("Field of view", manager.effectiveFieldOfView.ToString("F1") + " deg");
            EditorGUILayout.LabelField("Estimator", manager.isUsingClassicalFallback ? "classical fallback (no ONNX Runtime / model)" : "as configured");
            var coverage = manager.worldProbeCoverage;
            var fused = manager.worldProbeFramesFused;
            EditorGUILayout.LabelField("World probe", coverage.HasValue
                ? (coverage.Value * 100f).ToString("F0") + " % of the sphere seen, " + (fused.HasValue ? fused.Value.ToString() : "0") + " frames fused"
                : (manager.worldProbe ? "no estimate yet" : "off (every frame estimated alone)"));
            var sh = manager.currentUnitySh;
            if (sh == null) { EditorGUILayout.LabelField("No estimate yet."); return; }

            var est = manager.currentEstimate;
            if (est.HasValue)
            {
                var e = est.Value;
                if (e.mainLightDirection.HasValue) EditorGUILayout.Vector3Field("Main light direction", e.mainLightDirection.Value);
                if (e.mainLightColor.HasValue) EditorGUILayout.ColorField("Main light colour", e.mainLightColor.Value);
                if (e.mainLightIntensity.HasValue) EditorGUILayout.FloatField("Main light intensity", e.mainLightIntensity.Value);
                if (e.averageBrightness.HasValue) EditorGUILayout.FloatField("Average brightness", e.averageBrightness.Value);
            }

            UpdatePreview(sh);
            var rect = GUILayoutUtility.GetRect(PreviewSize, PreviewSize, GUILayout.ExpandWidth(false));
            EditorGUI.DrawPreviewTexture(rect, m_Preview);

            m_ShowNumbers = EditorGUILayout.Foldout(m_ShowNumbers, "SphericalHarmonicsL2 (27 coefficients, [channel, basis])");
            if (m_ShowNumbers)
            {
                for (int i = 0; i < 9; i++)
                {
                    EditorGUILayout.BeginHorizontal();
                    EditorGUILayout.LabelField(i + "  " + s_Basis[i], GUILayout.Width(70));
                    for (int c = 0; c < 3; c++) EditorGUILayout.SelectableLabel(sh[c * 9 + i].ToString("F4"), GUILayout.Height(EditorGUIUtility.singleLineHeight));
                    EditorGUILayout.EndHorizontal();
                }
            }
        }

        /// <summary>A sphere seen from -z (the viewer looks along +z, like a camera at the origin looking forward), shaded with ShadeSH9.</summary>
        void UpdatePreview(float[] sh)
        {
            if (m_Preview == null)
            {
                m_Preview = new Texture2D(PreviewSize, PreviewSize, TextureFormat.RGBA32, false);
                m_Preview.hideFlags = HideFlags.HideAndDontSave;
            }
            if (m_PreviewSh != null && System.Linq.Enumerable.SequenceEqual(m_PreviewSh, sh)) return;
            m_PreviewSh = sh;
            var rgb = new float[3];
            var pixels = new Color32[PreviewSize * PreviewSize];
            for (int y = 0; y < PreviewSize; y++)
            {
                for (int x = 0; x < PreviewSize; x++)
                {
                    float u = (x + 0.5f) / PreviewSize * 2f - 1f, v = (y + 0.5f) / PreviewSize * 2f - 1f;
                    float r2 = u * u + v * v;
                    if (r2 > 1f) { pixels[y * PreviewSize + x] = new Color32(0, 0, 0, 0); continue; }
                    // visible hemisphere faces the viewer: normal z is negative
                    ShPacking.EvaluateUnitySh(sh, u, v, -Mathf.Sqrt(1f - r2), rgb);
                    pixels[y * PreviewSize + x] = new Color(
                        Mathf.LinearToGammaSpace(Mathf.Clamp01(rgb[0])),
                        Mathf.LinearToGammaSpace(Mathf.Clamp01(rgb[1])),
                        Mathf.LinearToGammaSpace(Mathf.Clamp01(rgb[2])), 1f);
                }
            }
            m_Preview.SetPixels32(pixels);
            m_Preview.Apply(false);
        }
    }
}
