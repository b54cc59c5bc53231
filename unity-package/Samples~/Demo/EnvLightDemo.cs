using EnvLight;
using UnityEngine;

/// <summary>
/// Demo for the EnvLight package: shows the live estimate on screen, slowly turns the test objects
/// so the lighting is easy to judge, and toggles the estimate on and off with a key (B = blend to
/// the authored lighting, +/- = intensity multiplier).
/// </summary>
public class EnvLightDemo : MonoBehaviour
{
    [SerializeField] EnvLightManager m_Manager;
    [SerializeField] Transform[] m_Turntable = new Transform[0];
    [SerializeField] float m_DegreesPerSecond = 20f;

    EnvLightEstimate m_Last;
    int m_Count;
    double m_LastMs;

    void OnEnable()
    {
        if (m_Manager == null) m_Manager = FindObjectOfType<EnvLightManager>();
        if (m_Manager != null) m_Manager.estimateUpdated += OnEstimate;
    }

    void OnDisable()
    {
        if (m_Manager != null) m_Manager.estimateUpdated -= OnEstimate;
    }

    void OnEstimate(EnvLightEstimateEventArgs args)
    {
        m_Last = args.estimate;
        m_LastMs = args.processingMilliseconds;
        m_Count++;
    }

    void Update()
    {
        foreach (var t in m_Turntable)
            if (t != null) t.Rotate(Vector3.up, m_DegreesPerSecond * Time.deltaTime, Space.World);
        if (m_Manager == null) return;
#if ENABLE_LEGACY_INPUT_MANAGER
        // Keys only with the legacy Input Manager (projects on the Input System package alone would throw here).
        if (Input.GetKeyDown(KeyCode.B)) m_Manager.authoredBlend = m_Manager.authoredBlend > 0.5f ? 0f : 1f;
        if (Input.GetKeyDown(KeyCode.Equals) || Input.GetKeyDown(KeyCode.KeypadPlus)) m_Manager.intensityMultiplier *= 1.25f;
        if (Input.GetKeyDown(KeyCode.Minus) || Input.GetKeyDown(KeyCode.KeypadMinus)) m_Manager.intensityMultiplier /= 1.25f;
#endif
    }

    void OnGUI()
    {
        GUILayout.BeginArea(new Rect(10, 10, 460, 220), GUI.skin.box);
        if (m_Manager == null)
        {
            GUILayout.Label("No EnvLightManager in the scene.");
        }
        else
        {
            GUILayout.Label("EnvLight: " + m_Manager.status + "   estimates: " + m_Count + "   native: " + m_LastMs.ToString("F1") + " ms");
            GUILayout.Label("blend to authored (B): " + m_Manager.authoredBlend.ToString("F2") + "   intensity (+/-): " + m_Manager.intensityMultiplier.ToString("F2"));
            if (m_Last.averageBrightness.HasValue) GUILayout.Label("average brightness: " + m_Last.averageBrightness.Value.ToString("F3"));
            if (m_Last.colorCorrection.HasValue) GUILayout.Label("colour correction: " + m_Last.colorCorrection.Value);
            if (m_Last.mainLightDirection.HasValue) GUILayout.Label("main light direction: " + m_Last.mainLightDirection.Value.ToString("F2"));
            if (m_Last.mainLightIntensity.HasValue) GUILayout.Label("main light intensity: " + m_Last.mainLightIntensity.Value.ToString("F3"));
            if (m_Last.usedClassicalFallback) GUILayout.Label("classical estimator (no ONNX Runtime / model)");
        }
        GUILayout.EndArea();
    }
}
