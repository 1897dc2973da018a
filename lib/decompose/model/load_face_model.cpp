// Loading a model folder: finding its files by pattern, reading them and checking them against
// each other.
#include <facerelight/error.h>
#include <facerelight/face_model.h>

#include <algorithm>
#include <filesystem>
#include <set>

namespace fs = std::filesystem;

namespace facerelight {

namespace {

bool starts_with(const std::string& s, const std::string& p)
{
    return s.rfind(p, 0) == 0;
}
bool ends_with(const std::string& s, const std::string& p)
{
    return s.size() >= p.size() && s.compare(s.size() - p.size(), p.size(), p) == 0;
}
bool contains(const std::string& s, const std::string& p)
{
    return s.find(p) != std::string::npos;
}

// Among `names`, the one equal to `preferred`, else the one containing `tag` (if unique), else
// the only one; "" if none or ambiguous.
std::string pick(const std::vector<std::string>& names, const std::string& preferred,
                 const std::string& tag)
{
    for (const auto& n : names)
        if (n == preferred) return n;
    if (!tag.empty()) {
        std::vector<std::string> tagged;
        for (const auto& n : names)
            if (contains(n, tag)) tagged.push_back(n);
        if (tagged.size() == 1) return tagged.front();
    }
    return names.size() == 1 ? names.front() : std::string();
}

bool is_digits(const std::string& s)
{
    if (s.empty() || s.size() > 9) return false;
    return std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

void check_edges(const FaceModel& m, const std::string& path)
{
    const int nv = m.num_vertices();
    const int nt = int(m.triangles.size());
    auto has = [&](int face, int v) {
        const auto& t = m.triangles[std::size_t(face)];
        return t[0] == v || t[1] == v || t[2] == v;
    };
    for (std::size_t i = 0; i < m.edges.adjacent_vertices.size(); ++i) {
        const auto& v = m.edges.adjacent_vertices[i];
        const auto& f = m.edges.adjacent_faces[i];
        const std::string at = path + ": edge " + std::to_string(i);
        if (v[0] >= nv || v[1] >= nv)
            throw Error(at + " has a vertex outside [1, " + std::to_string(nv) + "] (1-based)");
        if (f[0] >= nt || f[1] >= nt)
            throw Error(at + " has a face outside [1, " + std::to_string(nt) + "] (1-based)");
        for (int face : f)
            if (face >= 0 && !(has(face, v[0]) && has(face, v[1])))
                throw Error(at + " is not an edge of its adjacent triangle " +
                            std::to_string(face + 1) + " (1-based)");
    }
}

}  // namespace

FaceModelFiles find_face_model_files(const std::string& dir)
{
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error(dir + ": not a model folder");
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.is_regular_file(ec)) names.push_back(e.path().filename().string());
    if (ec) throw Error(dir + ": cannot list folder: " + ec.message());
    std::sort(names.begin(), names.end());

    std::vector<std::string> shapes, blend, maps, contours, edges;
    for (const auto& n : names) {
        if (ends_with(n, ".bin") && contains(n, "blendshapes"))
            blend.push_back(n);
        else if (ends_with(n, ".bin") && contains(n, "_shape_"))
            shapes.push_back(n);
        else if (ends_with(n, ".txt") && starts_with(n, "ibug_to_"))
            maps.push_back(n);
        else if (ends_with(n, ".json") && contains(n, "model_contours"))
            contours.push_back(n);
        else if (ends_with(n, ".json") && contains(n, "edge_topology"))
            edges.push_back(n);
    }
    if (shapes.empty()) throw Error(dir + ": no face model (*_shape_*.bin) in the folder");
    if (shapes.size() > 1)
        throw Error(dir + ": several face models (" + shapes[0] + ", " + shapes[1] +
                    ", …); name the files explicitly");
    const std::string& shape = shapes.front();
    const std::size_t p = shape.find("_shape_");
    const std::string name = shape.substr(0, p);
    const std::string tag = shape.substr(p + 7, shape.size() - p - 7 - 4);

    const auto full = [&](const std::string& n) {
        return n.empty() ? std::string() : (fs::path(dir) / n).string();
    };
    FaceModelFiles f;
    f.shape = full(shape);
    f.mapping = full(pick(maps, "ibug_to_" + name + ".txt", ""));
    if (f.mapping.empty())
        throw Error(dir + ": no landmark mapping (ibug_to_" + name + ".txt) in the folder");
    f.blendshapes = full(pick(blend, "expression_blendshapes_" + tag + ".bin", tag));
    f.contours = full(pick(contours, name + "_model_contours.json", ""));
    f.edge_topology = full(pick(edges, name + "_" + tag + "_edge_topology.json", tag));
    return f;
}

FaceModel load_face_model(const FaceModelFiles& files)
{
    if (files.shape.empty()) throw Error("face model: no shape model file given");
    if (files.mapping.empty()) throw Error("face model: no landmark mapping file given");
    FaceModel m = read_morphable_model(files.shape);
    const int nv = m.num_vertices();

    if (!files.blendshapes.empty() && m.expression_kind == ExpressionKind::None) {
        Blendshapes b = read_blendshapes(files.blendshapes);
        if (b.deformations.cols() > 0 && b.deformations.rows() != m.mean.size())
            throw Error(files.blendshapes + ": blendshapes have " +
                        std::to_string(b.deformations.rows() / 3) + " vertices, the model " +
                        std::to_string(nv));
        m.expression_names = std::move(b.names);
        m.expressions = std::move(b.deformations);
        if (m.expressions.cols() == 0)
            m.expressions.resize(m.mean.size(), 0);
        else
            m.expression_kind = ExpressionKind::Blendshapes;
    }

    const LandmarkMappingFile map = read_landmark_mapping(files.mapping);
    for (const auto& [landmark, target] : map.mappings) {
        int vertex = -1;
        if (is_digits(target)) {
            vertex = std::stoi(target);
        } else {
            const auto it = m.landmark_definitions.find(target);
            if (it == m.landmark_definitions.end())
                throw Error(files.mapping + ": landmark " + std::to_string(landmark) +
                            " maps to '" + target + "', which the model does not define");
            vertex = it->second;
        }
        if (vertex < 0 || vertex >= nv)
            throw Error(files.mapping + ": landmark " + std::to_string(landmark) +
                        " maps to vertex " + std::to_string(vertex) + " but the model has " +
                        std::to_string(nv) + " vertices");
        m.landmark_vertices.push_back({landmark, vertex});
    }
    std::sort(
        m.landmark_vertices.begin(), m.landmark_vertices.end(),
        [](const LandmarkVertex& a, const LandmarkVertex& b) { return a.landmark < b.landmark; });
    m.contour_landmarks_right = map.contour_right;
    m.contour_landmarks_left = map.contour_left;

    if (!files.contours.empty()) {
        m.model_contour = read_model_contour(files.contours);
        for (const auto* side : {&m.model_contour.right, &m.model_contour.left})
            for (int v : *side)
                if (v >= nv)
                    throw Error(files.contours + ": contour vertex " + std::to_string(v) +
                                " is outside the model's " + std::to_string(nv) + " vertices");
    }

    if (!files.edge_topology.empty()) {
        m.edges = read_edge_topology(files.edge_topology);
        check_edges(m, files.edge_topology);
    } else {
        m.edges = edge_topology_from_triangles(m.triangles, nv);
    }
    return m;
}

FaceModel load_face_model(const std::string& dir)
{
    return load_face_model(find_face_model_files(dir));
}

}  // namespace facerelight
