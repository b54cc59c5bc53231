using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight
{
    /// <summary>
    /// The scene lighting the manager changes, and what it was before: RenderSettings' ambient and
    /// one driven Light. Each is captured before it is first written and restored exactly when it
    /// was written, independently: switching Apply Ambient off restores the ambient at once, and a
    /// Light assigned at run time has ITS authored colour captured (a restore never writes the
    /// zeroes of a light that was never captured).
    /// </summary>
    internal sealed class SceneLighting
    {
        // ambient
        bool m_HaveAuthoredAmbient;
        AmbientMode m_AuthoredMode;
        SphericalHarmonicsL2 m_AuthoredProbe;
        readonly float[] m_AuthoredProbeArray = new float[27];
        bool m_AmbientApplied;

        // light
        Light m_Light;
        bool m_HaveAuthoredLight;
        Quaternion m_AuthoredLightRotation;
        Color m_AuthoredLightColor;
        readonly float[] m_AuthoredLightColorArray = new float[3];
        float m_AuthoredLightIntensity;
        bool m_AuthoredUseColorTemperature;
        bool m_LightApplied;

        public Light light { get { return m_Light; } }
        public bool ambientApplied { get { return m_AmbientApplied; } }
        public bool lightApplied { get { return m_LightApplied; } }

        /// <summary>The authored ambient probe in Unity form (valid after <see cref="CaptureAmbient"/>).</summary>
        public float[] authoredProbe { get { return m_HaveAuthoredAmbient ? m_AuthoredProbeArray : null; } }
        /// <summary>The authored Light.color as stored (sRGB), or null without a captured light.</summary>
        public float[] authoredLightColor { get { return m_HaveAuthoredLight ? m_AuthoredLightColorArray : null; } }
        public float authoredLightIntensity { get { return m_AuthoredLightIntensity; } }
        public Quaternion authoredLightRotation { get { return m_AuthoredLightRotation; } }

        /// <summary>Remembers the ambient as it is now (the manager calls this when it becomes active).</summary>
        public void CaptureAmbient()
        {
            m_AuthoredMode = RenderSettings.ambientMode;
            m_AuthoredProbe = RenderSettings.ambientProbe;
            for (int c = 0; c < 3; c++)
                for (int i = 0; i < 9; i++)
                    m_AuthoredProbeArray[c * 9 + i] = m_AuthoredProbe[c, i];
            m_HaveAuthoredAmbient = true;
            m_AmbientApplied = false;
        }

        /// <summary>Makes <paramref name="light"/> the driven light: restores the previous one if it was driven and captures the new one's authored state.</summary>
        public void SetLight(Light light)
        {
            if (ReferenceEquals(light, m_Light) && (light == null || m_HaveAuthoredLight)) return;
            RestoreLight();
            m_Light = light;
            m_HaveAuthoredLight = false;
            if (light == null) return;
            m_AuthoredLightRotation = light.transform.rotation;
            m_AuthoredLightColor = light.color;
            m_AuthoredLightColorArray[0] = m_AuthoredLightColor.r; m_AuthoredLightColorArray[1] = m_AuthoredLightColor.g; m_AuthoredLightColorArray[2] = m_AuthoredLightColor.b;
            m_AuthoredLightIntensity = light.intensity;
            m_AuthoredUseColorTemperature = light.useColorTemperature;
            m_HaveAuthoredLight = true;
        }

        public void ApplyAmbient(SphericalHarmonicsL2 probe)
        {
            if (!m_HaveAuthoredAmbient) CaptureAmbient();
            // Skybox is the mode in which Unity shades with ambientProbe; the skybox material stays as authored.
            RenderSettings.ambientMode = AmbientMode.Skybox;
            RenderSettings.ambientProbe = probe;
            m_AmbientApplied = true;
        }

        public void RestoreAmbient()
        {
            if (!m_AmbientApplied) return;
            RenderSettings.ambientMode = m_AuthoredMode;
            RenderSettings.ambientProbe = m_AuthoredProbe;
            m_AmbientApplied = false;
        }

        /// <summary>Writes the light (colour already encoded for Unity's light colour space).</summary>
        public void ApplyLight(Quaternion rotation, Color color, float intensity)
        {
            if (m_Light == null || !m_HaveAuthoredLight) return;
            // A colour temperature would tint the estimated colour a second time.
            m_Light.useColorTemperature = false;
            m_Light.transform.rotation = rotation;
            m_Light.color = color;
            m_Light.intensity = intensity;
            m_LightApplied = true;
        }

        public void RestoreLight()
        {
            if (!m_LightApplied) return;
            m_LightApplied = false;
            if (m_Light == null || !m_HaveAuthoredLight) return;     // destroyed meanwhile: nothing to give back
            m_Light.transform.rotation = m_AuthoredLightRotation;
            m_Light.color = m_AuthoredLightColor;
            m_Light.intensity = m_AuthoredLightIntensity;
            m_Light.useColorTemperature = m_AuthoredUseColorTemperature;
        }

        public void RestoreAll()
        {
            RestoreAmbient();
            RestoreLight();
        }
    }
}
