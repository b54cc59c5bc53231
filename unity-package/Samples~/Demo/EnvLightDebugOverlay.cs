using EnvLight;
using UnityEngine;

/// <summary>
/// A small debug panel in WORLD space (a TextMesh that floats in front of the camera, so it is also
/// visible in a headset, where screen-space GUI is not): estimate rate, native time, estimator state
/// (CNN or classical fallback), world-probe coverage and frames fused ("off" without the world probe),
/// dropped frames and the manager's status.
/// </summary>
public class EnvLightDebugOverlay : MonoBehaviour
{
    [SerializeField] EnvLightManager m_Manager;
    [Tooltip("Panel position relative to the camera (metres).")]
    [SerializeField] Vector3 m_Offset = new Vector3(-0.45f, 0.25f, 1.2f);
    [SerializeField] float m_CharacterSize = 0.012f;

    TextMesh m_Text;
    float m_NextRefresh;

    public EnvLightManager manager { get { return m_Manager; } set { m_Manager = value; } }

    void Start()
    {
        var go = new GameObject("EnvLight debug overlay");
        m_Text = go.AddComponent<TextMesh>();
        m_Text.font = Resources.GetBuiltinResource<Font>("LegacyRuntime.ttf");
        if (m_Text.font != null) go.GetComponent<MeshRenderer>().sharedMaterial = m_Text.font.material;
        m_Text.characterSize = m_CharacterSize;
        m_Text.fontSize = 48;
        m_Text.anchor = TextAnchor.UpperLeft;
        m_Text.color = Color.white;
    }

    void OnDestroy() { if (m_Text != null) Destroy(m_Text.gameObject); }

    void LateUpdate()
    {
        if (m_Text == null) return;
        var cam = Camera.main;
        if (cam != null)
        {
            var t = m_Text.transform;
            var target = cam.transform.position + cam.transform.rotation * m_Offset;
            t.position = Vector3.Lerp(t.position, target, Mathf.Clamp01(Time.deltaTime * 4f));   // lazy follow
            t.rotation = Quaternion.Slerp(t.rotation, cam.transform.rotation, Mathf.Clamp01(Time.deltaTime * 4f));
        }
        if (Time.unscaledTime < m_NextRefresh) return;
        m_NextRefresh = Time.unscaledTime + 0.25f;        // text rebuilds allocate; four times a second is plenty
        m_Text.text = Describe(m_Manager != null ? m_Manager : EnvLightManager.active);
    }

    public static string Describe(EnvLightManager m)
    {
        if (m == null) return "EnvLight: no active manager";
        var coverage = m.worldProbeCoverage;
        return "EnvLight  " + m.status
            + "\nestimates/s  " + m.measuredEstimatesPerSecond.ToString("F1") + "   native " + m.lastProcessingMilliseconds.ToString("F1") + " ms"
            + "\nestimator  " + (m.isUsingClassicalFallback ? "CLASSICAL FALLBACK (no ONNX Runtime/model)" : "as configured")
            + "\nworld probe coverage  " + (coverage.HasValue ? (coverage.Value * 100f).ToString("F0") + " %   frames fused " + (m.worldProbeFramesFused ?? 0) : (m.worldProbe ? "n/a" : "off"))
            + "\ndropped frames  " + m.droppedFrames
            + "\nfield of view  " + m.effectiveFieldOfView.ToString("F0") + " deg";
    }
}
