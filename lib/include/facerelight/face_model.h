// The Surrey Face Model (and other eos morphable models of the same file format) and the files
// that go with it: expression blendshapes, the iBUG-68 → vertex landmark mapping, the model's
// jaw-contour vertices and the mesh's edge topology.
//
// Model: a PCA shape model (Blanz & Vetter 1999; the SFM is Huber et al., "A Multiresolution 3D
// Morphable Face Model and Fitting Framework", VISAPP 2016). A face is
//
//   S(α, ψ) = mean + rescaled_basis · α + expressions · ψ          (3N vector, mm)
//
// with α in standard deviations (prior N(0, I)) and ψ the blendshape weights (fitted ψ ≥ 0).
// Vectors of length 3N interleave the vertices: (x0, y0, z0, x1, y1, z1, …). Model space
// (DESIGN §4): millimetres, +x = subject's left, +y = up, +z = towards the viewer; triangles are
// counter-clockwise seen from the front. Exact file formats: docs/sfm_format.md (cereal binary
// archives, little-endian; MorphableModel format versions 1–4).
//
// Every reader validates what it reads (sizes, counts against the bytes left in the file, index
// ranges, finite values, the end of file exactly reached) and throws facerelight::Error with a
// one-line message naming the file and the fault; it never reads out of bounds or allocates from
// an unchecked count.
#pragma once

#include <facerelight/export.h>
#include <facerelight/mesh.h>

#include <Eigen/Core>

#include <array>
#include <map>
#include <string>
#include <vector>

namespace facerelight {

/// What kind of expression model a FaceModel carries.
enum class ExpressionKind {
    None,         ///< no expression model (expressions is 3N × 0)
    Blendshapes,  ///< columns of `expressions` are blendshape offsets (SFM; fitted with ψ ≥ 0)
    Pca,  ///< `expressions` is a rescaled PCA basis with mean `expression_mean` (ψ ~ N(0, I))
};

/// The edges of a triangle mesh (eos EdgeTopology), 0-based. Edge i joins vertices
/// adjacent_vertices[i][0] < adjacent_vertices[i][1] and borders triangles adjacent_faces[i];
/// a boundary edge has only one triangle, adjacent_faces[i][1], and adjacent_faces[i][0] == -1.
/// (The JSON file stores both 1-based, with 0 marking the missing face of a boundary edge.)
struct EdgeTopology {
    std::vector<std::array<int, 2>> adjacent_faces;     // E × 2 triangle indices (or -1)
    std::vector<std::array<int, 2>> adjacent_vertices;  // E × 2 vertex indices
};

/// Candidate model vertices of the front-facing jaw contour (eos ModelContour), 0-based, ordered
/// from near the eyebrows down to near the chin; `right` is the subject's right side.
struct ModelContour {
    std::vector<int> right;
    std::vector<int> left;
};

/// One iBUG landmark with a fixed model vertex.
struct LandmarkVertex {
    int landmark = 0;  ///< iBUG landmark number, 1-based (1…68)
    int vertex = 0;    ///< model vertex index, 0-based
};

/// The contents of a landmark-mapping TOML file (e.g. ibug_to_sfm.txt), unresolved: mapping
/// values are kept as written ("33", or a name that the model's landmark_definitions resolve).
struct LandmarkMappingFile {
    std::vector<std::pair<int, std::string>> mappings;  ///< (iBUG number 1…68, vertex or name)
    std::vector<int> contour_right;  ///< iBUG numbers of the subject's right face contour (1…8)
    std::vector<int> contour_left;   ///< iBUG numbers of the subject's left face contour (10…17)
};

/// Blendshapes of an expression_blendshapes_*.bin file.
struct Blendshapes {
    std::vector<std::string> names;  ///< E names
    Eigen::MatrixXf deformations;    ///< 3N × E offsets from the neutral shape (mm)
};

/// A morphable face model with everything the landmark fit needs. N vertices, K shape
/// components, E expression components.
struct FaceModel {
    int format_version = 0;  ///< MorphableModel version of the .bin file (1…4)

    Eigen::VectorXf mean;            ///< 3N mean shape (mm)
    Eigen::MatrixXf basis;           ///< 3N × K orthonormal PCA basis (columns)
    Eigen::VectorXf eigenvalues;     ///< K variances (mm²), decreasing
    Eigen::MatrixXf rescaled_basis;  ///< 3N × K, column k = basis column k · √eigenvalue k
    std::vector<std::array<int, 3>> triangles;  ///< T triangles, 0-based, counter-clockwise

    /// 2 × N per-vertex (u, v) in [0, 1] with v DOWN (an image-row coordinate), or 2 × 0. When
    /// texture_triangles is not empty (format version 4 with a separate uv topology) the columns
    /// are indexed by texture_triangles instead of by vertex.
    Eigen::Matrix2Xf texcoords;
    std::vector<std::array<int, 3>> texture_triangles;  ///< T × 3 uv indices, or empty

    ExpressionKind expression_kind = ExpressionKind::None;
    std::vector<std::string> expression_names;  ///< E names (blendshapes; empty for PCA)
    Eigen::MatrixXf expressions;                ///< 3N × E (see ExpressionKind)
    Eigen::VectorXf expression_mean;            ///< 3N for a PCA expression model, else empty

    std::map<std::string, int> landmark_definitions;  ///< named vertices (format version ≥ 3)

    std::vector<LandmarkVertex> landmark_vertices;  ///< iBUG → vertex, sorted by landmark
    std::vector<int> contour_landmarks_right;       ///< iBUG numbers, 1-based (1…8 for iBUG-68)
    std::vector<int> contour_landmarks_left;        ///< iBUG numbers, 1-based (10…17)
    ModelContour model_contour;                     ///< front-contour candidate vertices
    EdgeTopology edges;                             ///< edges of `triangles`

    int num_vertices() const { return int(mean.size() / 3); }
    int num_components() const { return int(basis.cols()); }
    int num_expressions() const { return int(expressions.cols()); }
};

/// The files of one model. Empty optional paths are skipped (see load_face_model).
struct FaceModelFiles {
    std::string shape;          ///< required: MorphableModel .bin (e.g. sfm_shape_3448.bin)
    std::string mapping;        ///< required: landmark mapping TOML (e.g. ibug_to_sfm.txt)
    std::string blendshapes;    ///< optional: expression_blendshapes_*.bin
    std::string contours;       ///< optional: model contour JSON (e.g. sfm_model_contours.json)
    std::string edge_topology;  ///< optional: edge topology JSON (e.g. sfm_3448_edge_topology.json)
};

/// Reads a MorphableModel .bin (format versions 1–4): fills format_version, mean, basis,
/// eigenvalues, rescaled_basis, triangles, texcoords, texture_triangles, an embedded expression
/// model and landmark_definitions. A colour model, if present, is validated and dropped
/// (facerelight estimates albedo from the photo). The other fields stay empty.
FACERELIGHT_API FaceModel read_morphable_model(const std::string& path);

/// Reads an eos blendshapes file (a cereal vector of (name, VectorXf)).
FACERELIGHT_API Blendshapes read_blendshapes(const std::string& path);

/// Reads a landmark-mapping TOML file: table [landmark_mappings] (bare or quoted keys = iBUG
/// numbers 1…68, integer or string values) and table [contour_landmarks] (arrays `right`,
/// `left` of integers or digit strings). Understands exactly the TOML these files use: tables,
/// bare/quoted keys, integers, strings, (multi-line) arrays, comments.
FACERELIGHT_API LandmarkMappingFile read_landmark_mapping(const std::string& path);

/// Reads a model-contour JSON file ({"model_contour": {"right_contour": […], "left_contour": […]}};
/// the root member is taken by position, as eos does).
FACERELIGHT_API ModelContour read_model_contour(const std::string& path);

/// Reads an edge-topology JSON file (1-based in the file, converted to 0-based).
FACERELIGHT_API EdgeTopology read_edge_topology(const std::string& path);

/// The edge topology of a triangle list: every unique edge once, ordered by (v0, v1), v0 < v1.
/// Throws Error if an edge is shared by more than two triangles (not a manifold mesh).
FACERELIGHT_API EdgeTopology
edge_topology_from_triangles(const std::vector<std::array<int, 3>>& triangles, int num_vertices);

/// Finds the files of a model in a folder by pattern: the one `*_shape_*.bin` (say
/// `<name>_shape_<tag>.bin`); `expression_blendshapes_<tag>.bin` (else the only
/// `*blendshapes*.bin`); `ibug_to_<name>.txt` (else the only `ibug_to_*.txt`);
/// `<name>_model_contours.json` (else the only `*model_contours*.json`);
/// `*<tag>*edge_topology*.json` (else the only `*edge_topology*.json`). Throws Error if the folder
/// does not exist, has no or several shape models, or no mapping file.
FACERELIGHT_API FaceModelFiles find_face_model_files(const std::string& dir);

/// Loads a model from its files and checks them against each other (blendshape and vertex
/// counts, mapped and contour vertices in range, edges consistent with the triangles). An
/// expression model embedded in the .bin takes precedence over a blendshapes file. Without an
/// edge-topology file the topology is computed from the triangles; without a contour file
/// model_contour stays empty (the fit then skips the front contour).
FACERELIGHT_API FaceModel load_face_model(const FaceModelFiles& files);
/// load_face_model(find_face_model_files(dir)).
FACERELIGHT_API FaceModel load_face_model(const std::string& dir);

/// The shape vector mean (+ expression_mean) + rescaled_basis·α + expressions·ψ (3N, mm). α may
/// have fewer than K entries (the first components), ψ fewer than E (or none).
FACERELIGHT_API Eigen::VectorXf model_shape(const FaceModel& model, const Eigen::VectorXf& alpha,
                                            const Eigen::VectorXf& psi);
/// A Mesh of a shape vector (3N) with the model's triangles and per-vertex texcoords (left
/// empty when the model's uvs are not per vertex).
FACERELIGHT_API Mesh model_mesh(const FaceModel& model, const Eigen::VectorXf& shape);

}  // namespace facerelight
