// Reflections (issue #26): the manager writes the native world probe's radiance into a reflection
// probe, against the stand-in engine and the real library.
using System;
using EnvLight;
using NUnit.Framework;
using UnityEngine;
using UnityEngine.Rendering;

namespace EnvLight.StubTests
{
    [TestFixture]
    public class ReflectionTests : StubFixture
    {
        const int W = 320, H = 240;

        /// <summary>Mean of the green channel over rows [<paramref name="row0"/>, <paramref name="row1"/>) of level
        /// <paramref name="mip"/>, face <paramref name="face"/> (RGBA half floats, rows from the top).</summary>
        static float MeanGreen(Cubemap cube, int mip, CubemapFace face, int row0, int row1)
        {
            var b = cube.StubLevelData(mip, face);
            Assert.IsNotNull(b, "level " + mip + " face " + face + " was set");
            int s = Math.Max(1, cube.width >> mip);
            double sum = 0;
            for (int t = row0 * s; t < row1 * s; t++)
            {
                int h = b[8 * t + 2] | (b[8 * t + 3] << 8), e = (h >> 10) & 31, m = h & 1023;
                sum += e == 0 ? m * Math.Pow(2, -24) : (1 + m / 1024.0) * Math.Pow(2, e - 15);
            }
            return (float)(sum / ((row1 - row0) * s));
        }

        [Test]
        public void TheWorldProbesRadianceGoesIntoTheManagersOwnReflectionProbe()
        {
            StubScene.MainCamera();
            var m = StubScene.InactiveManager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            m.reflectionFaceSize = 20;                     // rounded down to 16
            m.reflectionsPerSecond = 30f;
            m.gameObject.SetActive(true);
            Assert.AreEqual(16, m.reflectionFaceSize);
            Assert.IsTrue(StubControl.StepUntil(() => m.reflectionCubemap != null), m.status);
            var cube = m.reflectionCubemap;
            Assert.AreEqual(16, cube.width);
            Assert.AreEqual(5, cube.StubMipCount(), "the full chain: 16, 8, 4, 2, 1");
            var probes = StubControl.Objects<ReflectionProbe>();
            Assert.AreEqual(1, probes.Length, "the manager made one probe");
            var p = probes[0];
            Assert.AreEqual(ReflectionProbeMode.Custom, p.mode);
            Assert.AreSame(cube, p.customBakedTexture);
            Assert.Greater(p.size.x, 1000f, "the room is at infinity: the probe's box holds everything");
            Assert.Greater(p.importance, 1, "above the scene's default probes");
            // The camera looks along +z at a frame whose top third is bright: the +Z face's top rows (which come
            // first, Unity's orientation) are brighter than its bottom rows, on the sharper levels.
            for (int mip = 0; mip < 3; mip++)
            {
                int s = 16 >> mip;
                Assert.Greater(MeanGreen(cube, mip, CubemapFace.PositiveZ, 0, s / 4), 1.5f * MeanGreen(cube, mip, CubemapFace.PositiveZ, s - s / 4, s), "level " + mip);
            }
            int applies = cube.StubApplies();
            m.intensityMultiplier = 2f;
            Assert.IsTrue(StubControl.StepUntil(() => cube.StubApplies() > applies && p.intensity == 2f), "updates keep coming, at the manager's intensity");
            Assert.AreSame(cube, m.reflectionCubemap, "the same texture is refilled");
            m.enabled = false;
            Assert.AreEqual(0, StubControl.Objects<ReflectionProbe>().Length, "the own probe is removed with the manager");
            Assert.IsNull(m.reflectionCubemap);
        }

        [Test]
        public void AnAssignedProbeIsDrivenAndGivenBackAndReflectionsCanBeOff()
        {
            StubScene.MainCamera();
            var mine = new GameObject("authored probe").AddComponent<ReflectionProbe>();
            var authored = new Cubemap(4, TextureFormat.RGBAHalf, 1);
            mine.customBakedTexture = authored;
            mine.intensity = 0.7f;
            var m = StubScene.InactiveManager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H));
            m.reflectionProbe = mine;
            m.reflectionsPerSecond = 30f;
            m.gameObject.SetActive(true);
            Assert.IsTrue(StubControl.StepUntil(() => mine.customBakedTexture != authored), m.status);
            Assert.AreEqual(ReflectionProbeMode.Custom, mine.mode);
            Assert.AreEqual(64, m.reflectionCubemap.width, "the default face size: all 7 levels Unity reads");
            Assert.AreEqual(7, m.reflectionCubemap.StubMipCount());
            Assert.AreEqual(1, StubControl.Objects<ReflectionProbe>().Length, "no probe of its own");
            m.enabled = false;
            Assert.AreEqual(ReflectionProbeMode.Baked, mine.mode, "given back as it was");
            Assert.AreSame(authored, mine.customBakedTexture);
            Assert.AreEqual(0.7f, mine.intensity);

            // Off: no cube map is asked for, the probe keeps what it had.
            var off = StubScene.InactiveManager(StubScene.Texture(StubScene.CeilingFrame(W, H, H / 3), W, H), "off");
            off.reflections = false;
            off.reflectionProbe = mine;
            off.gameObject.SetActive(true);
            Assert.IsTrue(StubScene.RunUntilEstimate(off));
            Assert.IsTrue(StubScene.RunUntilEstimate(off));
            Assert.IsNull(off.reflectionCubemap);
            Assert.AreSame(authored, mine.customBakedTexture);
        }
    }
}
