// Per-renderer crops planned with the frame's own camera model.
using System;
using NUnit.Framework;

namespace EnvLight.Tests
{
    [TestFixture]
    public class CropPlannerTests
    {
        static float[] Box(float cx, float cy, float cz, float half)
        {
            var p = new float[24];
            for (int i = 0; i < 8; i++)
            {
                p[3 * i] = cx + ((i & 1) != 0 ? half : -half);
                p[3 * i + 1] = cy + ((i & 2) != 0 ? half : -half);
                p[3 * i + 2] = cz + ((i & 4) != 0 ? half : -half);
            }
            return p;
        }

        [Test]
        public void CentredTargetGivesACentredCropOfTheConfiguredFov()
        {
            var model = PinholeModel.FromHorizontalFov(90f, 4f / 3f);
            CropPlan plan;
            Assert.IsTrue(CropPlanner.Plan(Box(0, 0, 2, 0.05f), 8, model, 4f / 3f, 4f / 3f, 40f, 2f, out plan));
            Assert.AreEqual(0.5f, plan.X + plan.Width / 2, 1e-5f);
            Assert.AreEqual(0.5f, plan.Y + plan.Height / 2, 1e-5f);
            Assert.AreEqual(40f, plan.HorizontalFovDegrees, 1e-3f, "sized to the crop estimator's field of view, not the full frame's 90");
            Assert.AreEqual(plan.Width, plan.Height, 1e-5f, "same pixel aspect as the 4:3 frame");
            Assert.AreEqual(1f, plan.DirZ, 1e-6f);
        }

        [Test]
        public void OffAxisTargetLooksAlongTheRayThroughTheCropCentre()
        {
            var model = PinholeModel.FromHorizontalFov(80f, 16f / 9f);
            CropPlan plan;
            Assert.IsTrue(CropPlanner.Plan(Box(0.6f, 0.3f, 2f, 0.05f), 8, model, 16f / 9f, 4f / 3f, 30f, 2f, out plan));
            // the direction through the crop centre must project back to the crop centre
            float u, v;
            Assert.IsTrue(model.Project(plan.DirX, plan.DirY, plan.DirZ, out u, out v));
            Assert.AreEqual(plan.X + plan.Width / 2, u, 1e-4f);
            Assert.AreEqual(plan.Y + plan.Height / 2, v, 1e-4f);
            Assert.Greater(plan.DirX, 0.2f); Assert.Greater(plan.DirY, 0.1f);
            Assert.AreEqual(4f / 3f, plan.Width * 16f / (plan.Height * 9f), 1e-4f, "4:3 crop in a 16:9 frame");
        }

        [Test]
        public void PassthroughStyleIntrinsicsShiftTheCrop()
        {
            // MRUK-style pixel intrinsics with the principal point off centre (measured from the bottom-left):
            // a point straight ahead lands on the principal point, not on the image centre.
            var model = PinholeModel.FromPixels(870f, 870f, 655f, 470f, 1280f, 960f);
            float u, v;
            Assert.IsTrue(model.Project(0, 0, 1, out u, out v));
            Assert.AreEqual(655f / 1280f, u, 1e-6f); Assert.AreEqual(470f / 960f, v, 1e-6f);
            CropPlan plan;
            Assert.IsTrue(CropPlanner.Plan(Box(0, 0, 1.5f, 0.02f), 8, model, 1280f / 960f, 1280f / 960f, 30f, 2f, out plan));
            Assert.AreEqual(655f / 1280f, plan.X + plan.Width / 2, 1e-4f);
            Assert.AreEqual(0f, plan.DirX, 1e-4f, "the crop centre is the optical axis");
            Assert.AreEqual(2 * Math.Atan(1280 / (2 * 870.0)) * 180 / Math.PI, model.HorizontalFovDegrees, 1e-3);
        }

        [Test]
        public void CropsNearTheEdgeStayInsideAndTargetsBehindOrOutsideAreSkipped()
        {
            var model = PinholeModel.FromHorizontalFov(70f, 4f / 3f);
            CropPlan plan;
            Assert.IsTrue(CropPlanner.Plan(Box(1.3f, 0, 2, 0.05f), 8, model, 4f / 3f, 4f / 3f, 30f, 2f, out plan));
            Assert.GreaterOrEqual(plan.X, 0f); Assert.LessOrEqual(plan.X + plan.Width, 1f + 1e-6f);
            float u, v;
            model.Project(plan.DirX, plan.DirY, plan.DirZ, out u, out v);
            Assert.AreEqual(plan.X + plan.Width / 2, u, 1e-4f, "the direction follows the shifted crop, not the target");
            Assert.IsFalse(CropPlanner.Plan(Box(0, 0, -2, 0.05f), 8, model, 4f / 3f, 4f / 3f, 30f, 2f, out plan), "behind the camera");
            Assert.IsFalse(CropPlanner.Plan(Box(6f, 0, 2, 0.05f), 8, model, 4f / 3f, 4f / 3f, 30f, 2f, out plan), "outside the frame");
            Assert.IsTrue(CropPlanner.Plan(Box(0, 0, 1, 0.6f), 8, model, 4f / 3f, 4f / 3f, 30f, 2f, out plan));
            Assert.Greater(plan.HorizontalFovDegrees, 30f, "a big target gets a wider crop, and the plan says so");
        }
    }
}
