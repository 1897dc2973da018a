#include "style_patterns.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace facerelight::test {
namespace {

using V = Eigen::Vector2f;

// The relit shading's luminance over the face, and where the face is.
class Face {
public:
    explicit Face(const PatternInput& in) : m_in(in), m_img(*in.relit)
    {
        if (!in.unshadowed) throw std::invalid_argument("the unshadowed render is missing");
        const Image& im = *in.relit;
        m_w = im.width();
        m_h = im.height();
        const float* s[3] = {plane("shading.R"), plane("shading.G"), plane("shading.B")};
        const float* m = plane("mask.A");
        const float* n[3] = {plane("N.X"), plane("N.Y"), plane("N.Z")};
        const Channel* u[3] = {in.unshadowed->find("shading.R"), in.unshadowed->find("shading.G"),
                               in.unshadowed->find("shading.B")};
        if (!u[0] || !u[1] || !u[2] || in.unshadowed->pixel_count() != im.pixel_count())
            throw std::invalid_argument("the unshadowed render does not match");
        m_luma.resize(im.pixel_count());
        m_open.resize(im.pixel_count());
        m_on.resize(im.pixel_count());
        m_nz.resize(im.pixel_count());
        for (std::size_t i = 0; i < im.pixel_count(); ++i) {
            m_luma[i] = 0.2126f * s[0][i] + 0.7152f * s[1][i] + 0.0722f * s[2][i];
            m_open[i] =
                0.2126f * u[0]->data()[i] + 0.7152f * u[1]->data()[i] + 0.0722f * u[2]->data()[i];
            m_on[i] = m[i] >= 0.5f && (n[0][i] != 0.0f || n[1][i] != 0.0f || n[2][i] != 0.0f);
            m_nz[i] = n[2][i];
        }
        const Landmarks& lm = in.landmarks;
        m_iod = (lm[36] - lm[45]).norm();
    }

    float iod() const { return m_iod; }
    const V& lm(int k) const { return m_in.landmarks[std::size_t(k)]; }

    // Mean luminance of face pixels within `radius` (× iod) of p; NaN if none.
    double disc(const V& p, float radius = 0.07f) const { return mean(m_luma, p, radius); }
    // The cast-shadow fraction there: 1 − relit / unshadowed.
    double shadow(const V& p, float radius = 0.07f) const
    {
        const double open = mean(m_open, p, radius);
        return open > 1e-9 ? 1.0 - mean(m_luma, p, radius) / open : 0.0;
    }

    double mean(const std::vector<float>& plane, const V& p, float radius) const
    {
        const float r = radius * m_iod;
        const int x0 = std::max(0, int(std::floor(p.x() - r))),
                  x1 = std::min(m_w - 1, int(std::ceil(p.x() + r)));
        const int y0 = std::max(0, int(std::floor(p.y() - r))),
                  y1 = std::min(m_h - 1, int(std::ceil(p.y() + r)));
        double sum = 0.0;
        long count = 0;
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                if ((V(float(x), float(y)) - p).squaredNorm() > r * r) continue;
                const std::size_t i = std::size_t(y) * std::size_t(m_w) + std::size_t(x);
                if (!m_on[i]) continue;
                sum += plane[i];
                ++count;
            }
        return count > 0 ? sum / double(count) : std::nan("");
    }

    // Mean luminance of face pixels whose N.Z lies in [lo, hi).
    double by_normal_z(float lo, float hi) const
    {
        double sum = 0.0;
        long count = 0;
        for (std::size_t i = 0; i < m_luma.size(); ++i)
            if (m_on[i] && m_nz[i] >= lo && m_nz[i] < hi) {
                sum += m_luma[i];
                ++count;
            }
        return count > 0 ? sum / double(count) : std::nan("");
    }

    // The p-th percentile of the luminance over face pixels facing the camera (N.Z ≥ 0.3).
    double percentile(double p) const
    {
        std::vector<float> v;
        for (std::size_t i = 0; i < m_luma.size(); ++i)
            if (m_on[i] && m_nz[i] >= 0.3f) v.push_back(m_luma[i]);
        if (v.empty()) return std::nan("");
        auto nth = v.begin() + std::ptrdiff_t(p * double(v.size() - 1));
        std::nth_element(v.begin(), nth, v.end());
        return *nth;
    }

    // Landmark-placed points; side 0 = the image left, 1 = the image right.
    V eye_bottom(int side) const
    {
        return side == 0 ? V(0.5f * (lm(40) + lm(41))) : V(0.5f * (lm(46) + lm(47)));
    }
    V nostril(int side) const { return side == 0 ? lm(31) : lm(35); }
    V mouth_corner(int side) const { return side == 0 ? lm(48) : lm(54); }
    // Under the eye, a third of the way down to the nostrils, toward the nose: the Rembrandt
    // triangle's heart.
    V under_eye(int side) const
    {
        const V e = eye_bottom(side), n = nostril(side);
        return V(0.75f * e.x() + 0.25f * n.x(), e.y() + 0.4f * (n.y() - e.y()));
    }
    // The outer cheek at nose level, a quarter of the way in from the jaw line.
    V outer_cheek(int side) const
    {
        const V j = side == 0 ? lm(2) : lm(14);
        return j + 0.3f * (nostril(side) - j);
    }
    // Between the mouth corner and the jaw: where a Rembrandt nose shadow joins the cheek's.
    V lower_cheek(int side) const
    {
        const V j = side == 0 ? lm(4) : lm(12);
        return mouth_corner(side) + 0.4f * (j - mouth_corner(side));
    }
    // Beside the nostril, a third of the way down to the mouth corner: the loop shadow.
    V nose_shadow(int side) const
    {
        const V n = nostril(side);
        const float out = (side == 0 ? -1.0f : 1.0f) * 0.05f * m_iod;
        return n + 0.3f * (mouth_corner(side) - n) + V(out, 0.0f);
    }
    // The cheek beside the nose shadow, halfway down to the mouth corner and outward: lit in loop
    // lighting, where the nose shadow does not join the cheek's.
    V beside_nose(int side) const
    {
        const V n = nostril(side);
        const float out = (side == 0 ? -1.0f : 1.0f) * 0.2f * m_iod;
        return n + 0.5f * (mouth_corner(side) - n) + V(out, 0.0f);
    }
    // The largest cast-shadow fraction among discs beside the nostril on `side`, from just
    // outside it down toward the mouth corner: where a nose shadow falls differs from face to
    // face.
    double nose_cast(int side) const
    {
        const V n = nostril(side);
        const float out = side == 0 ? -1.0f : 1.0f;
        double best = 0.0;
        for (float a : {0.15f, 0.3f, 0.45f})
            for (float b : {0.0f, 0.05f, 0.1f}) {
                const double v =
                    shadow(n + a * (mouth_corner(side) - n) + V(out * b * m_iod, 0.0f));
                if (v > best) best = v;
            }
        return best;
    }
    // The largest cast-shadow fraction below the nose, in discs from just under it two thirds of
    // the way down to the top of the upper lip (landmarks 33 → 51).
    double under_nose_cast() const
    {
        double best = 0.0;
        for (float a : {0.2f, 0.35f, 0.5f, 0.65f})
            best = std::max(best, shadow(lm(33) + a * (lm(51) - lm(33)), 0.05f));
        return best;
    }
    V under_nose() const { return lm(33) + 0.4f * (lm(51) - lm(33)); }
    V upper_lip() const { return 0.5f * (lm(51) + lm(62)); }
    V chin() const { return lm(8) + 0.35f * (lm(57) - lm(8)); }
    V ridge(int side) const { return lm(29) + V((side == 0 ? -1.0f : 1.0f) * 0.08f * m_iod, 0.0f); }

private:
    const float* plane(const char* name) const
    {
        const Channel* c = m_img.find(name);
        if (!c) throw std::invalid_argument(std::string("relit image has no ") + name);
        return c->data();
    }

    const PatternInput& m_in;
    const Image& m_img;
    int m_w = 0, m_h = 0;
    float m_iod = 1.0f;
    std::vector<float> m_luma, m_open, m_nz;
    std::vector<char> m_on;
};

// Collects named values and the first failed condition.
class Verdict {
public:
    explicit Verdict(PatternResult& r) : m_r(r) { m_r.why = "ok"; }
    double value(const std::string& name, double v)
    {
        m_r.values[name] = v;
        return v;
    }
    // Requires `ok`; `what` says what the pattern needs.
    void require(bool ok, const std::string& what)
    {
        if (!ok && m_failed == 0) m_r.why = what;
        m_failed += ok ? 0 : 1;
    }
    bool passed() const { return m_failed == 0; }

private:
    PatternResult& m_r;
    int m_failed = 0;
};

// The two under-eye cheeks (image left, image right), recorded in the verdict.
std::pair<double, double> cheeks(const Face& f, Verdict& v)
{
    return {v.value("cheek_left", f.disc(f.under_eye(0))),
            v.value("cheek_right", f.disc(f.under_eye(1)))};
}

double ratio(double a, double b)
{
    return b > 1e-9 ? a / b : (a > 1e-9 ? 1e9 : 1.0);
}

// |a − b| / mean: how far two regions are from equal.
double asymmetry(double a, double b)
{
    return std::fabs(a - b) / std::max(1e-9, 0.5 * (a + b));
}

// Rembrandt: under the far eye a lit triangle, closed by the nose's cast shadow on one side and
// the cheek's shadow on the other, which meet below it; the shadow side several stops down.
PatternResult rembrandt(const Face& f, int lit, int dark)
{
    PatternResult r;
    Verdict v(r);
    const double key = v.value("lit_cheek", f.disc(f.under_eye(lit)));
    const double tri = v.value("triangle", f.disc(f.under_eye(dark)));
    const double cheek = v.value("outer_cheek", f.disc(f.outer_cheek(dark)));
    const double low = v.value("lower_cheek", f.disc(f.lower_cheek(dark)));
    const double beside = v.value("beside_nose", f.disc(f.beside_nose(dark)));
    const double cast = v.value("nose_cast", f.nose_cast(dark));
    v.require(ratio(tri, key) >= 0.3, "no lit triangle under the far eye");
    v.require(cast >= 0.35, "the nose casts no shadow beside it");
    v.require(ratio(cheek, tri) <= 0.45, "the far cheek is not in shadow beside the triangle");
    v.require(ratio(std::max(low, beside), tri) <= 0.45,
              "the nose and cheek shadows do not meet below the triangle");
    return r;
}

// Loop: a small nose shadow toward the mouth corner, cast by a key to one side; it does not join
// the cheek's shadow (the cheek beside and below it is lit and not in the cast shadow).
PatternResult loop(const Face& f, int lit, int dark)
{
    PatternResult r;
    Verdict v(r);
    const double key = v.value("lit_cheek", f.disc(f.under_eye(lit)));
    const double far = v.value("far_cheek", f.disc(f.under_eye(dark)));
    const double beside = v.value("beside_nose", f.disc(f.beside_nose(dark)));
    const double cast = v.value("nose_cast", f.nose_cast(dark));
    const double cast_lit = v.value("nose_cast_lit_side", f.nose_cast(lit));
    const double cast_beside = v.value("beside_cast", f.shadow(f.beside_nose(dark)));
    const double cast_under = v.value("under_nose_cast", f.under_nose_cast());
    v.require(cast >= 0.25, "the nose casts no shadow beside the nostril");
    v.require(cast_lit <= 0.1, "the nose shadow is not on one side");
    v.require(cast_beside <= 0.1 && ratio(beside, key) >= 0.35,
              "the nose shadow joins the cheek shadow");
    v.require(cast_under <= 0.3, "the nose shadow lies under the nose, not beside it");
    v.require(ratio(far, key) >= 0.6 && ratio(far, key) <= 0.95,
              "the face is not lit from one side with the far cheek open");
    return r;
}

// Butterfly: symmetric, the nose's shadow under it, not reaching the lip line; a soft key.
// Paramount: the same from a hard, high key — a deep, crisp shadow under the nose.
PatternResult butterfly(const Face& f, bool hard)
{
    PatternResult r;
    Verdict v(r);
    const auto [left, right] = cheeks(f, v);
    const double under = v.value("under_nose_cast", f.under_nose_cast());
    const double lip = v.value("upper_lip_cast", f.shadow(f.upper_lip(), 0.05f));
    const double side = v.value("beside_nose_cast",
                                std::max(f.shadow(f.nose_shadow(0)), f.shadow(f.nose_shadow(1))));
    v.require(asymmetry(left, right) <= 0.1, "not symmetric");
    v.require(side <= 0.15, "the nose shadow falls beside the nose, not under it");
    if (!hard) {
        v.require(under >= 0.25, "no shadow under the nose");
        v.require(lip <= 0.15, "the nose shadow reaches the lip line");
    } else {
        // Paramount is butterfly lighting from a hard source: a deeper shadow, which may come
        // closer to the lip.
        v.require(under >= 0.4, "no deep shadow under the nose");
        v.require(lip <= 0.25, "the nose shadow covers the lip");
    }
    return r;
}

// Clamshell: a frontal key above and a reflector below: symmetric, no cast shadow under the nose
// or the chin (the reflector opens them), yet modelled (the outer cheeks fall off, unlike flat).
PatternResult clamshell(const Face& f)
{
    PatternResult r;
    Verdict v(r);
    const auto [left, right] = cheeks(f, v);
    const double cheeks = 0.5 * (left + right);
    const double under = v.value("under_nose", f.disc(f.under_nose(), 0.05f));
    const double cast = v.value("under_nose_cast", f.under_nose_cast());
    const double chin = v.value("chin", f.disc(f.chin()));
    const double outer =
        v.value("outer_cheeks", 0.5 * (f.disc(f.outer_cheek(0)) + f.disc(f.outer_cheek(1))));
    v.require(asymmetry(left, right) <= 0.1, "not symmetric");
    v.require(ratio(under, cheeks) >= 0.9 && cast <= 0.15,
              "the shadow under the nose is not opened by a fill from below");
    v.require(ratio(chin, cheeks) >= 0.85, "the chin is not lit from below");
    v.require(ratio(outer, cheeks) <= 0.75, "no modelling: the outer cheeks do not fall off");
    v.require(ratio(f.by_normal_z(-1.0f, 0.35f), f.by_normal_z(0.9f, 1.01f)) <= 1.0,
              "the front is not lit");
    return r;
}

// Split: one half lit, the other several stops down but not black, the terminator on the nose.
PatternResult split(const Face& f, int lit, int dark)
{
    PatternResult r;
    Verdict v(r);
    const double key =
        v.value("lit_cheek", std::max(f.disc(f.under_eye(lit)), f.disc(f.outer_cheek(lit))));
    const double far = v.value("far_cheek", f.disc(f.under_eye(dark)));
    const double far_low = v.value("far_lower_cheek", f.disc(f.lower_cheek(dark)));
    const double ridge_lit = v.value("ridge_lit", f.disc(f.ridge(lit), 0.04f));
    const double ridge_dark = v.value("ridge_dark", f.disc(f.ridge(dark), 0.04f));
    const double stops = v.value("stops", std::log2(ratio(key, std::max(far, far_low))));
    v.require(stops >= 2.5, "the shadow side is not several stops down");
    v.require(stops <= 6.0, "the shadow side is black");
    v.require(ratio(ridge_lit, ridge_dark) >= 3.0, "the terminator does not run along the nose");
    return r;
}

// Rim: a bright outline, a dim front.
PatternResult rim(const Face& f)
{
    PatternResult r;
    Verdict v(r);
    const double edge = v.value("edge", f.by_normal_z(-1.0f, 0.35f));
    const double front = v.value("front", f.by_normal_z(0.9f, 1.01f));
    const double left = v.value("cheek_left", f.disc(f.outer_cheek(0)));
    const double right = v.value("cheek_right", f.disc(f.outer_cheek(1)));
    const double nose =
        v.value("nose_sides", std::max(f.disc(f.ridge(0), 0.04f), f.disc(f.ridge(1), 0.04f)));
    v.require(ratio(edge, front) >= 3.0, "the outline is not bright against the front");
    v.require(asymmetry(left, right) <= 0.3, "the outline is not on both sides");
    v.require(ratio(nose, edge) <= 0.5, "the nose is as bright as the outline");
    return r;
}

// Flat: almost no contrast anywhere on the face.
PatternResult flat(const Face& f)
{
    PatternResult r;
    Verdict v(r);
    const auto [left, right] = cheeks(f, v);
    const double p10 = v.value("p10", f.percentile(0.1)), p90 = v.value("p90", f.percentile(0.9));
    v.require(ratio(p90, p10) <= 1.8, "too much contrast for flat light");
    v.require(ratio(f.by_normal_z(-1.0f, 0.35f), f.by_normal_z(0.9f, 1.01f)) <= 1.0,
              "the front is not lit");
    v.require(asymmetry(left, right) <= 0.1, "not symmetric");
    return r;
}

// Broad / short: the key on the side turned toward (broad) or away from (short) the camera: for
// a face with yaw > 0 (turned toward the image right), the broad side is the image left.
PatternResult broad_short(const Face& f, bool broad, float yaw)
{
    PatternResult r;
    Verdict v(r);
    const auto [left, right] = cheeks(f, v);
    v.value("yaw", yaw);
    v.require(std::fabs(yaw) >= 5.0f, "the face is frontal: no broad or short side");
    const bool broad_is_left = yaw > 0.0f;
    const bool lit_left = left > right;
    v.require(ratio(std::max(left, right), std::min(left, right)) >= 1.05,
              "the face is not lit from one side");
    v.require(lit_left == (broad ? broad_is_left : !broad_is_left),
              broad ? "the key is not on the side turned toward the camera"
                    : "the key is not on the side turned away from the camera");
    return r;
}

}  // namespace

std::string PatternResult::summary() const
{
    std::string s = (pass ? "pass" : "FAIL: " + why) + " [";
    bool first = true;
    for (const auto& [k, v] : values) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%s%s=%.3g", first ? "" : " ", k.c_str(), v);
        s += buf;
        first = false;
    }
    return s + "]";
}

const std::vector<std::string>& checked_styles()
{
    static const std::vector<std::string> styles = {"rembrandt", "loop",  "butterfly", "paramount",
                                                    "clamshell", "split", "rim",       "flat",
                                                    "broad",     "short"};
    return styles;
}

PatternResult check_pattern(const std::string& style, const PatternInput& in)
{
    const Face f(in);
    const int lit = in.key_on_left ? 0 : 1, dark = 1 - lit;
    PatternResult r;
    if (style == "rembrandt")
        r = rembrandt(f, lit, dark);
    else if (style == "loop")
        r = loop(f, lit, dark);
    else if (style == "butterfly")
        r = butterfly(f, false);
    else if (style == "paramount")
        r = butterfly(f, true);
    else if (style == "clamshell")
        r = clamshell(f);
    else if (style == "split")
        r = split(f, lit, dark);
    else if (style == "rim")
        r = rim(f);
    else if (style == "flat")
        r = flat(f);
    else if (style == "broad" || style == "short")
        r = broad_short(f, style == "broad", in.yaw_deg);
    else
        throw std::invalid_argument("no pattern check for style " + style);
    r.pass = r.why == "ok";
    for (const auto& [k, v] : r.values)
        if (std::isnan(v)) {
            r.pass = false;
            r.why = "region " + k + " is off the face";
        }
    return r;
}

Scene without_cast_shadows(const Scene& scene)
{
    Scene out = scene;
    for (Light& l : out.lights) l.shadows.reset();
    return out;
}

long black_pixels(const Image& relit, const Image& source)
{
    const Channel* c[3] = {relit.find("R"), relit.find("G"), relit.find("B")};
    const Channel* o[3] = {source.find("R"), source.find("G"), source.find("B")};
    const Channel* a[3] = {relit.find("albedo.R"), relit.find("albedo.G"), relit.find("albedo.B")};
    const Channel* s[3] = {source.find("shading.R"), source.find("shading.G"),
                           source.find("shading.B")};
    const Channel* m = relit.find("mask.A");
    const Channel* matte = relit.find("matte.A");  // absent in version 1: the face only
    for (int k = 0; k < 3; ++k)
        if (!c[k] || !o[k] || !a[k] || !s[k] || !m)
            throw std::invalid_argument("not a relit AOV image");
    if (source.pixel_count() != relit.pixel_count())
        throw std::invalid_argument("the source does not match the relit image");
    constexpr float kFirstCode = 1.0f / 255.0f / 12.92f;
    auto black = [&](const Channel* const* p, std::size_t i) {
        return p[0]->data()[i] < kFirstCode && p[1]->data()[i] < kFirstCode &&
               p[2]->data()[i] < kFirstCode;
    };
    long n = 0;
    for (std::size_t i = 0; i < relit.pixel_count(); ++i) {
        const bool face = m->data()[i] >= 0.5f;
        const bool person = face || (matte && matte->data()[i] >= 0.5f);
        if (!person || !black(c, i) || black(o, i)) continue;
        float albedo = 0.0f;
        for (int k = 0; k < 3; ++k) {
            float ak = a[k]->data()[i];
            // Beyond the face, the pixel's own reflectance I / s_old: at the outline the file's
            // albedo is the nearby person's colour (for the relight's mixing), not this pixel's.
            if (!face) ak = std::min(ak, o[k]->data()[i] / std::max(s[k]->data()[i], 1e-3f));
            albedo = std::max(albedo, ak);
        }
        if (albedo >= kBlackAlbedo) ++n;
    }
    return n;
}

OutlineGain outline_gain(const Image& relit, const Image& source)
{
    const Channel* c[3] = {relit.find("R"), relit.find("G"), relit.find("B")};
    const Channel* o[3] = {source.find("R"), source.find("G"), source.find("B")};
    const Channel* matte = source.find("matte.A");
    const Channel* mask = source.find("mask.A");
    const Channel* nz = source.find("N.Z");
    for (int k = 0; k < 3; ++k)
        if (!c[k] || !o[k] || !matte || !mask || !nz)
            throw std::invalid_argument("not a version-2 AOV image");
    if (source.pixel_count() != relit.pixel_count())
        throw std::invalid_argument("the source does not match the relit image");
    const int w = source.width(), h = source.height();
    cv::Mat person(h, w, CV_8U), dist;
    double face_px = 0.0, face_x = 0.0;
    int top = h, bottom = -1;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
            const bool in = matte->data()[i] > 0.5f;
            person.at<std::uint8_t>(y, x) = in ? 255 : 0;
            if (in) top = std::min(top, y), bottom = std::max(bottom, y);
            if (mask->data()[i] >= 0.5f) face_px += 1.0, face_x += x;
        }
    if (face_px < 1.0) throw std::invalid_argument("no face in the matte");
    const double centre = face_x / face_px;
    cv::distanceTransform(person, dist, cv::DIST_L2, 3);
    const float reach = 0.08f * float(std::sqrt(face_px));
    const int last_row = bottom - int(0.15f * float(bottom - top));
    auto luma = [](const Channel* const* p, std::size_t i) {
        return 0.2126f * p[0]->data()[i] + 0.7152f * p[1]->data()[i] + 0.0722f * p[2]->data()[i];
    };
    std::vector<float> side[2], front;
    for (int y = 0; y <= last_row; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
            const float gain = luma(c, i) / std::max(luma(o, i), 1e-3f);
            if (mask->data()[i] >= 0.5f) {
                if (nz->data()[i] > 0.9f) front.push_back(gain);
            } else if (matte->data()[i] >= 0.9f && dist.at<float>(y, x) < reach) {
                side[double(x) < centre ? 0 : 1].push_back(gain);
            }
        }
    auto quantile = [](std::vector<float>& v, double q) {
        if (v.empty()) return 0.0;
        const auto k = std::ptrdiff_t(q * double(v.size() - 1));
        std::nth_element(v.begin(), v.begin() + k, v.end());
        return double(v[std::size_t(k)]);
    };
    OutlineGain g;
    g.left_px = long(side[0].size());
    g.right_px = long(side[1].size());
    g.front_px = long(front.size());
    g.left = quantile(side[0], 0.5);
    g.right = quantile(side[1], 0.5);
    g.front = quantile(front, 0.9);
    return g;
}

long unlit_pixels(const Image& relit)
{
    const Channel* s[3] = {relit.find("shading.R"), relit.find("shading.G"),
                           relit.find("shading.B")};
    const Channel* matte = relit.find("matte.A");
    const Channel* mask = relit.find("mask.A");
    for (int k = 0; k < 3; ++k)
        if (!s[k] || !matte || !mask) throw std::invalid_argument("not a relit version-2 image");
    auto luma = [&](std::size_t i) {
        return 0.2126f * s[0]->data()[i] + 0.7152f * s[1]->data()[i] + 0.0722f * s[2]->data()[i];
    };
    std::vector<float> face;
    for (std::size_t i = 0; i < relit.pixel_count(); ++i)
        if (mask->data()[i] >= 0.5f) face.push_back(luma(i));
    if (face.empty()) throw std::invalid_argument("no face in the matte");
    std::nth_element(face.begin(), face.begin() + std::ptrdiff_t(face.size() / 2), face.end());
    const float floor = kUnlit * face[face.size() / 2];
    long n = 0;
    for (std::size_t i = 0; i < relit.pixel_count(); ++i)
        if (matte->data()[i] >= 0.5f && !(luma(i) >= floor)) ++n;
    return n;
}

}  // namespace facerelight::test
