// The planner runs only the passes a scene asks for: proven by the returned plan AND by the
// per-kind execution counters that the pass kernels themselves increment.
#include "relight/pass_counters.h"
#include "relight_test_util.h"

#include <facerelight/error.h>
#include <facerelight/relight.h>

#include <gtest/gtest.h>

#include <array>

namespace facerelight {
namespace {

using relight_detail::pass_executions;
using test::directional;

constexpr PassKind kKinds[] = {PassKind::Matte,        PassKind::Shadow,   PassKind::DiffuseSh,
                               PassKind::DiffuseExact, PassKind::Specular, PassKind::CollapseCheck,
                               PassKind::Composite};

// Kernel executions per kind during `fn`.
template <class Fn>
std::array<std::int64_t, 7> executions(Fn fn)
{
    std::array<std::int64_t, 7> before{}, after{};
    for (PassKind k : kKinds) before[std::size_t(k)] = pass_executions(k);
    fn();
    for (PassKind k : kKinds) after[std::size_t(k)] = pass_executions(k) - before[std::size_t(k)];
    return after;
}

bool name_has(const RelightPass& p, const char* word)
{
    return p.name.find(word) != std::string::npos;
}

const Image& face_aov()
{
    static const Image img = [] {
        SyntheticAovOptions o;
        o.width = 96;
        o.height = 96;
        o.shape = SyntheticShape::Face;
        return make_synthetic_aov(o);
    }();
    return img;
}

TEST(RelightPlanner, NoShadowOrSpecularPassUnlessAsked)
{
    Light point;
    point.type = LightType::Point;
    point.position = Eigen::Vector3f(60.0f, 60.0f, 300.0f);
    const Scene scene =
        test::scene_of({directional(30, 20), directional(130, 10), point, test::ambient(0.1f)});
    const RelightPlan plan = plan_relight(scene);
    EXPECT_EQ(plan.count(PassKind::Shadow), 0);
    EXPECT_EQ(plan.count(PassKind::Specular), 0);
    for (const RelightPass& p : plan.passes) {
        EXPECT_FALSE(name_has(p, "shadow")) << p.name;
        EXPECT_FALSE(name_has(p, "specular")) << p.name;
    }
    // The key and the ambient collapse into ONE SH pass; the rim and the point light stay exact.
    EXPECT_EQ(plan.count(PassKind::DiffuseSh), 1);
    EXPECT_EQ(plan.count(PassKind::DiffuseExact), 2);
    Image out;
    RelightResult r;
    const auto ran = executions([&] { r = relight(out, face_aov(), scene); });
    EXPECT_EQ(ran[std::size_t(PassKind::Shadow)], 0);
    EXPECT_EQ(ran[std::size_t(PassKind::Specular)], 0);
    EXPECT_EQ(ran[std::size_t(PassKind::DiffuseSh)], 1);
    EXPECT_EQ(ran[std::size_t(PassKind::DiffuseExact)], 2);
    EXPECT_EQ(ran[std::size_t(PassKind::Composite)], 1);
    EXPECT_EQ(ran[std::size_t(PassKind::CollapseCheck)], 0);
    EXPECT_EQ(r.plan.passes.size(), plan.passes.size());
}

TEST(RelightPlanner, ShadowsAndSpecularRunWhenAsked)
{
    Light key = directional(40, 30);
    key.name = "key";
    key.shadows = ShadowEffect{2.0f};
    key.specular = SpecularEffect{0.2f, 0.4f};
    const Scene scene = test::scene_of({key, directional(-40, 0, 0.3f)});
    Image out;
    RelightResult r;
    const auto ran = executions([&] { r = relight(out, face_aov(), scene); });
    EXPECT_EQ(ran[std::size_t(PassKind::Shadow)], 1);
    EXPECT_EQ(ran[std::size_t(PassKind::Specular)], 1);
    EXPECT_EQ(ran[std::size_t(PassKind::DiffuseExact)], 1);  // the key (its fill collapses)
    EXPECT_EQ(ran[std::size_t(PassKind::DiffuseSh)], 1);
    EXPECT_EQ(r.plan.count(PassKind::Shadow), 1);
    EXPECT_EQ(r.plan.count(PassKind::Specular), 1);
    int shadow_named = 0, specular_named = 0;
    for (const RelightPass& p : r.plan.passes) {
        EXPECT_EQ(name_has(p, "shadow"), p.kind == PassKind::Shadow) << p.name;
        EXPECT_EQ(name_has(p, "specular"), p.kind == PassKind::Specular) << p.name;
        shadow_named += name_has(p, "shadow");
        specular_named += name_has(p, "specular");
        EXPECT_GE(p.milliseconds, 0.0);
        EXPECT_FALSE(p.what.empty());
    }
    EXPECT_EQ(shadow_named, 1);
    EXPECT_EQ(specular_named, 1);
    // Order: the shadow before the diffuse and specular terms that use it, composite last.
    EXPECT_EQ(r.plan.passes.front().kind, PassKind::Matte);
    EXPECT_EQ(r.plan.passes.back().kind, PassKind::Composite);
}

TEST(RelightPlanner, LightNamesNeverLeakShadowOrSpecularIntoOtherPasses)
{
    Light a = directional(130, 0);
    a.name = "no_shadow_rim";
    Light b = directional(-130, 0);
    b.name = "Specular Kicker";
    const RelightPlan plan = plan_relight(test::scene_of({a, b}));
    for (const RelightPass& p : plan.passes) {
        EXPECT_FALSE(name_has(p, "shadow")) << p.name;
        EXPECT_FALSE(name_has(p, "pecular")) << p.name;
    }
}

TEST(RelightPlanner, RimStyleKeepsItsRimsExact)
{
    const RelightPlan plan = plan_relight(find_style("rim").scene);
    int rims = 0;
    for (const RelightPass& p : plan.passes)
        if (p.kind == PassKind::DiffuseExact) {
            EXPECT_EQ(p.name.rfind("diffuse-exact:rim_", 0), 0u) << p.name;
            EXPECT_NE(p.what.find("SH-9 cannot carry"), std::string::npos) << p.what;
            ++rims;
        }
    EXPECT_EQ(rims, 2);
    EXPECT_EQ(plan.count(PassKind::DiffuseSh), 1);  // fill + ambient
}

TEST(RelightPlanner, ExactEvaluatesEveryLightAndMeasuresTheCollapse)
{
    const Scene scene = test::scene_of(
        {directional(30, 20, 1.5f), directional(-50, 10, 0.5f), test::ambient(0.05f)});
    RelightOptions o;
    o.exact = true;
    const RelightPlan plan = plan_relight(scene, o);
    EXPECT_EQ(plan.count(PassKind::DiffuseExact), 2);
    EXPECT_EQ(plan.count(PassKind::DiffuseSh), 1);  // the SH ambient is SH by nature
    EXPECT_EQ(plan.count(PassKind::CollapseCheck), 1);
    Image out;
    const RelightResult r = relight(out, face_aov(), scene, o);
    ASSERT_TRUE(r.collapse.has_value());
    // Two lights of total intensity 2: the SH-9 error bound of DESIGN §4 scales with it.
    EXPECT_GT(r.collapse->max, 0.0f);
    EXPECT_LT(r.collapse->max, 0.1f * 2.0f);
    EXPECT_LT(r.collapse->rms, 0.04f * 2.0f);
    // Without exact, no collapse check.
    EXPECT_FALSE(relight(out, face_aov(), scene).collapse.has_value());
}

TEST(RelightPlanner, ModeAndStrengthComeFromOptionsThenScene)
{
    Scene scene = test::scene_of({directional(0, 0)});
    scene.mode = RelightMode::Ratio;
    scene.strength = 0.25f;
    RelightPlan plan = plan_relight(scene);
    EXPECT_EQ(plan.mode, RelightMode::Ratio);
    EXPECT_FLOAT_EQ(plan.strength, 0.25f);
    RelightOptions o;
    o.mode = RelightMode::Albedo;
    o.strength = 0.75f;
    plan = plan_relight(scene, o);
    EXPECT_EQ(plan.mode, RelightMode::Albedo);
    EXPECT_FLOAT_EQ(plan.strength, 0.75f);
}

TEST(RelightPlanner, RefusesEmptyScenesAndBadOptions)
{
    EXPECT_THROW(plan_relight(Scene{}), Error);
    const Scene scene = test::scene_of({directional(0, 0)});
    RelightOptions o;
    o.strength = 1.5f;
    EXPECT_THROW(plan_relight(scene, o), Error);
    o = {};
    o.ratio_guard = 0.0f;
    EXPECT_THROW(plan_relight(scene, o), Error);
    o = {};
    o.face = 2;  // the synthetic image has one face
    Image out;
    EXPECT_THROW(relight(out, face_aov(), scene, o), Error);
}

}  // namespace
}  // namespace facerelight
