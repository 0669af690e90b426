// Writers for TetGen, Medit, VTK XML and Gmsh, and the regions and holes of a closed surface.
//
// Each writer builds the whole text in memory, then hands it to write_text_file_atomically,
// so a failure never leaves a partial file. Formats, as published by their authors:
// - TetGen 1.5 (.poly, .smesh, .node, .ele, .face): H. Si, "TetGen User's Manual", §5.
// - Medit (.mesh): P. Frey, "MEDIT: an interactive mesh visualization software", INRIA
//   RT-0253, appendix; "MeshVersionFormatted 2" means double-precision reals.
// - VTK XML (.vtp, .vtu): "VTK File Formats", the VTK User's Guide, XML section.
// - Gmsh (.msh 4.1): the Gmsh reference manual, "MSH file format".

#include "rdmesh/export.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <span>
#include <sstream>
#include <utility>

#include "rdmesh/errors.h"
#include "rdmesh/exact_checks.h"
#include "rdmesh/io.h"

namespace fs = std::filesystem;

namespace rdmesh {
namespace {

// 17 significant digits make every double survive the round trip through text.
constexpr int kDigits = 17;

std::ostringstream text_stream() {
  std::ostringstream os;
  os.precision(kDigits);
  return os;
}

// The uses of each edge by the triangles, to find the triangles along a curve edge.
class EdgeUses {
 public:
  explicit EdgeUses(const TriangleMesh& mesh) : uses_(sorted_edge_uses(mesh.triangles)) {}

  // The uses of the edge {a, b}: none when it is not an edge of the mesh.
  std::span<const EdgeUse> of(std::uint32_t a, std::uint32_t b) const {
    const std::pair<std::uint32_t, std::uint32_t> key = std::minmax(a, b);
    const auto before = [](const EdgeUse& u, const std::pair<std::uint32_t, std::uint32_t>& k) {
      return std::pair(u.lo, u.hi) < k;
    };
    const auto first = std::lower_bound(uses_.begin(), uses_.end(), key, before);
    auto last = first;
    while (last != uses_.end() && last->lo == key.first && last->hi == key.second) ++last;
    return {first, last};
  }

 private:
  std::vector<EdgeUse> uses_;  // ordered by (lo, hi, triangle, corner)
};

std::vector<int> patch_markers(const SurfaceLabels& labels) {
  std::vector<int> marker(labels.facet_patch.size());
  for (std::size_t t = 0; t < marker.size(); ++t)
    marker[t] = static_cast<int>(labels.facet_patch[t]) + 1;
  return marker;
}

// --------------------------------------------------------------------------------------
// Regions.

// Distance along the ray (origin, direction) to the triangle (a, b, c), or +inf when the ray
// misses it (Möller–Trumbore). Double precision is enough: it only sizes a step.
double ray_triangle_distance(const Vec3& origin, const Vec3& direction, const Vec3& a,
                             const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a;
  const Vec3 e2 = c - a;
  const Vec3 h = cross(direction, e2);
  const double det = dot(e1, h);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (det == 0.0) return kInf;
  const Vec3 s = origin - a;
  const double u = dot(s, h) / det;
  if (u < 0.0 || u > 1.0) return kInf;
  const Vec3 q = cross(s, e1);
  const double v = dot(direction, q) / det;
  if (v < 0.0 || u + v > 1.0) return kInf;
  const double t = dot(e2, q) / det;
  return t > 0.0 ? t : kInf;
}

// A point just inside triangle t of a closed component: from its centroid along the inward
// normal, halfway to the nearest other triangle of the mesh that way, so that no triangle
// lies between the two (up to the rounding of the double-precision ray test, which the caller
// checks exactly).
Vec3 point_inside_at(const TriangleMesh& mesh, std::uint32_t t, bool inside_out) {
  const auto& tri = mesh.triangles[t];
  const Vec3& a = mesh.vertices[tri[0]];
  const Vec3& b = mesh.vertices[tri[1]];
  const Vec3& d = mesh.vertices[tri[2]];
  const Vec3 centroid = (a + b + d) / 3.0;
  Vec3 inward = -normalized(cross(b - a, d - a));
  if (inside_out) inward = -inward;
  double nearest = std::numeric_limits<double>::infinity();
  for (std::uint32_t o = 0; o < mesh.triangles.size(); ++o) {
    if (o == t) continue;
    const auto& other = mesh.triangles[o];
    nearest = std::min(nearest, ray_triangle_distance(centroid, inward, mesh.vertices[other[0]],
                                                      mesh.vertices[other[1]],
                                                      mesh.vertices[other[2]]));
  }
  if (!(nearest < std::numeric_limits<double>::infinity()))
    nearest = std::sqrt(norm(cross(b - a, d - a)));  // an open component: a small step
  return centroid + 0.5 * nearest * inward;
}

// --------------------------------------------------------------------------------------
// Surface writers.

// TetGen's node list: "<#points> 3 0 0", then "<i> x y z", 1-based.
void tetgen_nodes(std::ostringstream& os, const std::vector<Vec3>& vertices) {
  os << "# Part 1 - node list\n" << vertices.size() << " 3 0 0\n";
  for (std::size_t i = 0; i < vertices.size(); ++i)
    os << i + 1 << ' ' << vertices[i].x << ' ' << vertices[i].y << ' ' << vertices[i].z << '\n';
}

// TetGen's hole and region lists (parts 3 and 4 of .poly and .smesh). A region line is
// "<i> x y z <region number> <volume constraint>", −1 meaning none.
void tetgen_holes_and_regions(std::ostringstream& os, const SolidRegions& regions) {
  os << "# Part 3 - hole list\n" << regions.hole_components.size() << '\n';
  for (std::size_t i = 0; i < regions.hole_components.size(); ++i) {
    const Vec3& p = regions.inner_point[regions.hole_components[i]];
    os << i + 1 << ' ' << p.x << ' ' << p.y << ' ' << p.z << '\n';
  }
  os << "# Part 4 - region attributes list\n" << regions.region_components.size() << '\n';
  for (std::size_t i = 0; i < regions.region_components.size(); ++i) {
    const Vec3& p = regions.inner_point[regions.region_components[i]];
    os << i + 1 << ' ' << p.x << ' ' << p.y << ' ' << p.z << ' ' << i + 1 << " -1\n";
  }
}

// `marker` is #F, `meaning` what a marker is (for the header line: "component", "patch").
std::string poly_text(const TriangleMesh& mesh, const SolidRegions& regions,
                      const std::vector<int>& marker, const char* meaning, bool smesh) {
  std::ostringstream os = text_stream();
  os << "# rdmesh surface: " << (smesh ? "TetGen .smesh" : "TetGen .poly")
     << ", facet markers = " << meaning << " + 1\n";
  tetgen_nodes(os, mesh.vertices);
  os << "# Part 2 - facet list\n" << mesh.triangles.size() << " 1\n";
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    if (smesh) {
      os << "3 " << tri[0] + 1 << ' ' << tri[1] + 1 << ' ' << tri[2] + 1 << ' ' << marker[t]
         << '\n';
    } else {
      // One polygon, no facet hole, the boundary marker; then the polygon.
      os << "1 0 " << marker[t] << "\n3 " << tri[0] + 1 << ' ' << tri[1] + 1 << ' ' << tri[2] + 1
         << '\n';
    }
  }
  tetgen_holes_and_regions(os, regions);
  return os.str();
}

void medit_vertices(std::ostringstream& os, const std::vector<Vec3>& vertices) {
  os << "MeshVersionFormatted 2\nDimension 3\n\nVertices\n" << vertices.size() << '\n';
  for (const Vec3& v : vertices) os << v.x << ' ' << v.y << ' ' << v.z << " 0\n";
}

void medit_triangles(std::ostringstream& os,
                     const std::vector<std::array<std::uint32_t, 3>>& triangles,
                     const std::vector<int>& reference) {
  os << "\nTriangles\n" << triangles.size() << '\n';
  for (std::size_t t = 0; t < triangles.size(); ++t)
    os << triangles[t][0] + 1 << ' ' << triangles[t][1] + 1 << ' ' << triangles[t][2] + 1 << ' '
       << reference[t] << '\n';
}

std::vector<int> component_markers(const SolidRegions& regions) {
  std::vector<int> marker(regions.component_of_triangle.size());
  for (std::size_t t = 0; t < marker.size(); ++t)
    marker[t] = static_cast<int>(regions.component_of_triangle[t]) + 1;
  return marker;
}

// The curves' ends, ascending and once each: of every curve (`open_only` false), or of the
// curves that are not closed (their corners).
std::vector<std::uint32_t> curve_ends(const std::vector<std::vector<std::uint32_t>>& curves,
                                      bool open_only) {
  std::vector<std::uint32_t> ends;
  for (const auto& curve : curves)
    if (!open_only || curve.front() != curve.back()) {
      ends.push_back(curve.front());
      ends.push_back(curve.back());
    }
  std::sort(ends.begin(), ends.end());
  ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
  return ends;
}

// The curves as Medit edges (reference curve + 1), all of them ridges, and the ends of the
// open ones as corners. Ridges (MMG's MG_GEO) make MMG keep two normals along the curve,
// whatever its own ridge angle (-ar) or -nr; the labels do not say which curves are sharp,
// and a ridge along a border (which MMG makes a ridge itself) or a user's curve on a smooth
// part only costs two close normals. Corners (MG_CRN) keep the curve ends in place; required
// vertices and edges would forbid remeshing them, which is the user's call, not the mesh's.
void medit_curves(std::ostringstream& os, const SurfaceLabels& labels) {
  if (labels.curves.empty()) return;
  std::size_t edges = 0;
  for (const auto& curve : labels.curves) edges += curve.size() - 1;
  os << "\nEdges\n" << edges << '\n';
  for (std::size_t c = 0; c < labels.curves.size(); ++c)
    for (std::size_t i = 0; i + 1 < labels.curves[c].size(); ++i)
      os << labels.curves[c][i] + 1 << ' ' << labels.curves[c][i + 1] + 1 << ' ' << c + 1 << '\n';
  // Ridges and corners list indices (1-based) into Edges and Vertices.
  os << "\nRidges\n" << edges << '\n';
  for (std::size_t e = 0; e < edges; ++e) os << e + 1 << '\n';
  const std::vector<std::uint32_t> corners = curve_ends(labels.curves, true);
  if (corners.empty()) return;
  os << "\nCorners\n" << corners.size() << '\n';
  for (std::uint32_t v : corners) os << v + 1 << '\n';
}

// `labels` null: the triangles' references are `reference` and there is no curve.
std::string medit_surface_text(const TriangleMesh& mesh, const std::vector<int>& reference,
                               const SurfaceLabels* labels) {
  std::ostringstream os = text_stream();
  medit_vertices(os, mesh.vertices);
  medit_triangles(os, mesh.triangles, reference);
  if (labels) medit_curves(os, *labels);
  os << "\nEnd\n";
  return os.str();
}

void vtk_points(std::ostringstream& os, const std::vector<Vec3>& vertices) {
  os << "      <Points>\n"
        "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& v : vertices) os << "          " << v.x << ' ' << v.y << ' ' << v.z << '\n';
  os << "        </DataArray>\n      </Points>\n";
}

// Connectivity and offsets of cells, each a sequence of vertex ids (triangles, tetrahedra,
// polylines).
template <class Cells>
void vtk_cells(std::ostringstream& os, const Cells& cells) {
  os << "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& cell : cells) {
    os << "         ";
    for (std::uint32_t v : cell) os << ' ' << v;
    os << '\n';
  }
  os << "        </DataArray>\n"
        "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  std::size_t offset = 0;
  for (const auto& cell : cells) os << "          " << (offset += cell.size()) << '\n';
  os << "        </DataArray>\n";
}

using CellArray = std::pair<const char*, std::vector<int>>;

// Integer cell arrays, the first one the active scalars.
void vtk_cell_data(std::ostringstream& os, const std::vector<CellArray>& arrays) {
  os << "      <CellData Scalars=\"" << arrays.front().first << "\">\n";
  for (const auto& [name, values] : arrays) {
    os << "        <DataArray type=\"Int32\" Name=\"" << name << "\" format=\"ascii\">\n";
    for (int v : values) os << "          " << v << '\n';
    os << "        </DataArray>\n";
  }
  os << "      </CellData>\n";
}

void vtk_cell_ints(std::ostringstream& os, const char* name, const std::vector<int>& values) {
  vtk_cell_data(os, {{name, values}});
}

std::string vtk_header(const char* type) {
  return std::string("<?xml version=\"1.0\"?>\n<VTKFile type=\"") + type +
         "\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <" + type + ">\n";
}

// `component` is #F. Without labels, the triangles and a `component` array; with them,
// the curves as lines too. VTK numbers the cells of a PolyData piece Verts, Lines, Strips,
// Polys in that order, and a cell array runs over all of them in that order: the lines'
// values come first.
std::string vtp_text(const TriangleMesh& mesh, const std::vector<std::uint32_t>& component,
                     const SurfaceLabels* labels, const EdgeUses* edges) {
  const std::size_t lines = labels ? labels->curves.size() : 0;
  std::ostringstream os = text_stream();
  os << vtk_header("PolyData") << "    <Piece NumberOfPoints=\"" << mesh.vertices.size()
     << "\" NumberOfVerts=\"0\" NumberOfLines=\"" << lines
     << "\" NumberOfStrips=\"0\" NumberOfPolys=\"" << mesh.triangles.size() << "\">\n";
  vtk_points(os, mesh.vertices);
  if (labels) {
    os << "      <Lines>\n";
    vtk_cells(os, labels->curves);
    os << "      </Lines>\n";
  }
  os << "      <Polys>\n";
  vtk_cells(os, mesh.triangles);
  os << "      </Polys>\n";
  std::vector<int> component_cells;
  // A curve runs along edges of one edge-connected component: that of its first edge.
  for (std::size_t c = 0; c < lines; ++c)
    component_cells.push_back(static_cast<int>(
        component[edges->of(labels->curves[c][0], labels->curves[c][1]).front().triangle]));
  for (std::uint32_t id : component) component_cells.push_back(static_cast<int>(id));
  if (!labels) {
    vtk_cell_ints(os, "component", component_cells);
  } else {
    std::vector<int> patch(lines, -1);
    std::vector<int> curve(lines + mesh.triangles.size(), -1);
    for (std::uint32_t p : labels->facet_patch) patch.push_back(static_cast<int>(p));
    for (std::size_t c = 0; c < lines; ++c) curve[c] = static_cast<int>(c);
    vtk_cell_data(os, {{"patch", patch}, {"curve", curve}, {"component", component_cells}});
  }
  os << "    </Piece>\n  </PolyData>\n</VTKFile>\n";
  return os.str();
}

// The nodes of each Gmsh entity, by dimension (0, 1, 2) and tag − 1, ascending. Each node
// goes on the entity of lowest dimension it lies on (Gmsh's own rule: a curve holds its
// inner nodes, its end nodes are its bounding points'); among the surfaces, on that of the
// first triangle using it; on surface 1 when no triangle does.
std::array<std::vector<std::vector<std::uint32_t>>, 3> gmsh_nodes(
    const TriangleMesh& mesh, const std::vector<std::uint32_t>& surface_of_triangle,
    std::size_t surfaces, const std::vector<std::uint32_t>& points,
    const std::vector<std::vector<std::uint32_t>>& curves) {
  std::vector<std::pair<int, std::size_t>> entity(mesh.vertices.size(), {-1, 0});
  for (std::size_t i = 0; i < points.size(); ++i) entity[points[i]] = {0, i + 1};
  for (std::size_t c = 0; c < curves.size(); ++c)
    for (std::uint32_t v : curves[c])
      if (entity[v].first < 0) entity[v] = {1, c + 1};
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t])
      if (entity[v].first < 0) entity[v] = {2, surface_of_triangle[t] + 1};
  std::array<std::vector<std::vector<std::uint32_t>>, 3> nodes;
  nodes[0].resize(points.size());
  nodes[1].resize(curves.size());
  nodes[2].resize(std::max<std::size_t>(surfaces, 1));
  for (std::uint32_t v = 0; v < mesh.vertices.size(); ++v) {
    const auto [dim, tag] = entity[v].first < 0 ? std::pair<int, std::size_t>{2, 1} : entity[v];
    nodes[dim][tag - 1].push_back(v);
  }
  return nodes;
}

// The curves along each surface's triangles, as Gmsh's signed bounding curve tags: + when
// the curve runs the way a triangle on that side runs along its edge (the surface's boundary
// orientation), − otherwise; by tag, + first. A curve with the surface on both sides (a
// crease inside one patch) is inside it, not on its boundary: listed with both signs, like
// an OpenCASCADE seam, Gmsh finds the patch's boundary not a closed loop and cannot remesh
// it (measured with Gmsh 4.8.4: Merge; CreateGeometry; Mesh 2); left out, it can, and the
// curve keeps its own entity.
std::vector<std::vector<long>> gmsh_bounding_curves(
    const std::vector<std::uint32_t>& surface_of_triangle, std::size_t surfaces,
    const std::vector<std::vector<std::uint32_t>>& curves, const EdgeUses* edges) {
  std::vector<std::vector<long>> bounding(surfaces);
  for (std::size_t c = 0; c < curves.size(); ++c)
    for (std::size_t i = 0; i + 1 < curves[c].size(); ++i) {
      const std::uint32_t a = curves[c][i];
      for (const EdgeUse& use : edges->of(a, curves[c][i + 1])) {
        const bool along = use.forward == (a == use.lo);
        bounding[surface_of_triangle[use.triangle]].push_back(along ? long(c + 1) : -long(c + 1));
      }
    }
  for (auto& tags : bounding) {
    std::sort(tags.begin(), tags.end(), [](long x, long y) {
      return std::abs(x) != std::abs(y) ? std::abs(x) < std::abs(y) : x > y;
    });
    tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
    std::vector<long> one_side;
    for (std::size_t i = 0; i < tags.size(); ++i) {
      const bool pair_next = i + 1 < tags.size() && tags[i + 1] == -tags[i];
      const bool pair_prev = i > 0 && tags[i - 1] == -tags[i];
      if (!pair_next && !pair_prev) one_side.push_back(tags[i]);
    }
    tags = std::move(one_side);
  }
  return bounding;
}

// Gmsh 4.1 (see export.h for the layout). `surface_of_triangle` is #F, ids below `surfaces`;
// without labels there is no point, no curve and no physical group: one surface entity per
// component. Node and element tags are 1-based and dense: triangle t is element t + 1, the
// curves' lines follow in curve order.
std::string msh_text(const TriangleMesh& mesh,
                     const std::vector<std::uint32_t>& surface_of_triangle, std::size_t surfaces,
                     const SurfaceLabels* labels, const EdgeUses* edges) {
  static const std::vector<std::vector<std::uint32_t>> kNoCurves;
  const auto& curves = labels ? labels->curves : kNoCurves;
  const std::size_t nv = mesh.vertices.size();
  const std::vector<std::uint32_t> points = curve_ends(curves, false);
  auto point_tag = [&](std::uint32_t v) {
    return long(std::lower_bound(points.begin(), points.end(), v) - points.begin()) + 1;
  };
  const auto nodes = gmsh_nodes(mesh, surface_of_triangle, surfaces, points, curves);
  const auto bounding = gmsh_bounding_curves(surface_of_triangle, surfaces, curves, edges);
  std::vector<Box3> surface_box(surfaces);
  std::vector<std::vector<std::uint32_t>> elements(surfaces);
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    elements[surface_of_triangle[t]].push_back(t);
    for (std::uint32_t v : mesh.triangles[t])
      surface_box[surface_of_triangle[t]].extend(mesh.vertices[v]);
  }
  std::size_t line_count = 0;
  for (const auto& curve : curves) line_count += curve.size() - 1;

  auto write_box = [](std::ostringstream& os, const Box3& box) {
    if (box.empty())  // a patch without a facet: no extent
      os << " 0 0 0 0 0 0";
    else
      os << ' ' << box.min.x << ' ' << box.min.y << ' ' << box.min.z << ' ' << box.max.x << ' '
         << box.max.y << ' ' << box.max.z;
  };
  std::ostringstream os = text_stream();
  os << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  if (labels) {
    os << "$PhysicalNames\n" << curves.size() + surfaces << '\n';
    for (std::size_t c = 0; c < curves.size(); ++c)
      os << "1 " << c + 1 << " \"curve_" << c + 1 << "\"\n";
    for (std::size_t p = 0; p < surfaces; ++p)
      os << "2 " << p + 1 << " \"patch_" << p + 1 << "\"\n";
    os << "$EndPhysicalNames\n";
  }
  os << "$Entities\n" << points.size() << ' ' << curves.size() << ' ' << surfaces << " 0\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec3& p = mesh.vertices[points[i]];
    os << i + 1 << ' ' << p.x << ' ' << p.y << ' ' << p.z << " 0\n";
  }
  for (std::size_t c = 0; c < curves.size(); ++c) {
    Box3 box;
    for (std::uint32_t v : curves[c]) box.extend(mesh.vertices[v]);
    os << c + 1;
    write_box(os, box);
    os << " 1 " << c + 1 << " 2 " << point_tag(curves[c].front()) << ' '
       << -point_tag(curves[c].back()) << '\n';
  }
  for (std::size_t s = 0; s < surfaces; ++s) {
    os << s + 1;
    write_box(os, surface_box[s]);
    if (labels)
      os << " 1 " << s + 1;
    else
      os << " 0";
    os << ' ' << bounding[s].size();
    for (long tag : bounding[s]) os << ' ' << tag;
    os << '\n';
  }
  os << "$EndEntities\n";

  std::size_t node_blocks = 0;
  for (const auto& dim : nodes)
    for (const auto& block : dim) node_blocks += block.empty() ? 0 : 1;
  os << "$Nodes\n" << node_blocks << ' ' << nv << ' ' << (nv == 0 ? 0 : 1) << ' ' << nv << '\n';
  for (int d = 0; d < 3; ++d)
    for (std::size_t i = 0; i < nodes[d].size(); ++i) {
      if (nodes[d][i].empty()) continue;
      os << d << ' ' << i + 1 << " 0 " << nodes[d][i].size() << '\n';
      for (std::uint32_t v : nodes[d][i]) os << v + 1 << '\n';
      for (std::uint32_t v : nodes[d][i])
        os << mesh.vertices[v].x << ' ' << mesh.vertices[v].y << ' ' << mesh.vertices[v].z << '\n';
    }
  os << "$EndNodes\n";

  // Element type 1 is the 2-node line, type 2 the 3-node triangle.
  std::size_t element_blocks = curves.size();
  for (const auto& block : elements) element_blocks += block.empty() ? 0 : 1;
  const std::size_t ne = mesh.triangles.size() + line_count;
  os << "$Elements\n"
     << element_blocks << ' ' << ne << ' ' << (ne == 0 ? 0 : 1) << ' ' << ne << '\n';
  std::size_t line_tag = mesh.triangles.size();
  for (std::size_t c = 0; c < curves.size(); ++c) {
    os << "1 " << c + 1 << " 1 " << curves[c].size() - 1 << '\n';
    for (std::size_t i = 0; i + 1 < curves[c].size(); ++i)
      os << ++line_tag << ' ' << curves[c][i] + 1 << ' ' << curves[c][i + 1] + 1 << '\n';
  }
  for (std::size_t s = 0; s < surfaces; ++s) {
    if (elements[s].empty()) continue;
    os << "2 " << s + 1 << " 2 " << elements[s].size() << '\n';
    for (std::uint32_t t : elements[s]) {
      const auto& tri = mesh.triangles[t];
      os << t + 1 << ' ' << tri[0] + 1 << ' ' << tri[1] + 1 << ' ' << tri[2] + 1 << '\n';
    }
  }
  os << "$EndElements\n";
  return os.str();
}

// --------------------------------------------------------------------------------------
// Tetrahedral mesh writers.

void check_tet_mesh(const std::string& path, const TetMesh& mesh) {
  const std::size_t n = mesh.vertices.size();
  auto bad = [&](const std::string& what) {
    throw IoError("cannot write '" + path + "': " + what);
  };
  if (mesh.tetrahedron_region.size() != mesh.tetrahedra.size())
    bad("the tetrahedra and their regions differ in number");
  if (mesh.boundary_face_marker.size() != mesh.boundary_faces.size())
    bad("the boundary faces and their markers differ in number");
  for (const Vec3& v : mesh.vertices)
    if (!is_finite(v)) bad("a vertex coordinate is not finite");
  for (const auto& t : mesh.tetrahedra)
    for (std::uint32_t v : t)
      if (v >= n)
        bad("a tetrahedron uses vertex " + std::to_string(v) + " of " + std::to_string(n));
  for (const auto& f : mesh.boundary_faces)
    for (std::uint32_t v : f)
      if (v >= n)
        bad("a boundary face uses vertex " + std::to_string(v) + " of " + std::to_string(n));
}

std::string medit_tet_text(const TetMesh& mesh) {
  std::ostringstream os = text_stream();
  medit_vertices(os, mesh.vertices);
  medit_triangles(os, mesh.boundary_faces, mesh.boundary_face_marker);
  os << "\nTetrahedra\n" << mesh.tetrahedra.size() << '\n';
  for (std::size_t t = 0; t < mesh.tetrahedra.size(); ++t) {
    for (std::uint32_t v : mesh.tetrahedra[t]) os << v + 1 << ' ';
    os << mesh.tetrahedron_region[t] << '\n';
  }
  os << "\nEnd\n";
  return os.str();
}

std::string vtu_text(const TetMesh& mesh) {
  std::ostringstream os = text_stream();
  os << vtk_header("UnstructuredGrid") << "    <Piece NumberOfPoints=\"" << mesh.vertices.size()
     << "\" NumberOfCells=\"" << mesh.tetrahedra.size() << "\">\n";
  vtk_points(os, mesh.vertices);
  os << "      <Cells>\n";
  vtk_cells(os, mesh.tetrahedra);
  // VTK_TETRA is cell type 10.
  os << "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < mesh.tetrahedra.size(); ++i) os << "          10\n";
  os << "        </DataArray>\n      </Cells>\n";
  vtk_cell_ints(os, "region", mesh.tetrahedron_region);
  os << "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  return os.str();
}

std::string node_text(const TetMesh& mesh) {
  std::ostringstream os = text_stream();
  tetgen_nodes(os, mesh.vertices);
  return os.str();
}

// "<#tetrahedra> 4 1", then "<i> a b c d <region>".
std::string ele_text(const TetMesh& mesh) {
  std::ostringstream os = text_stream();
  os << mesh.tetrahedra.size() << " 4 1\n";
  for (std::size_t t = 0; t < mesh.tetrahedra.size(); ++t) {
    os << t + 1;
    for (std::uint32_t v : mesh.tetrahedra[t]) os << ' ' << v + 1;
    os << ' ' << mesh.tetrahedron_region[t] << '\n';
  }
  return os.str();
}

// "<#faces> 1", then "<i> a b c <marker>".
std::string face_text(const TetMesh& mesh) {
  std::ostringstream os = text_stream();
  os << mesh.boundary_faces.size() << " 1\n";
  for (std::size_t f = 0; f < mesh.boundary_faces.size(); ++f) {
    const auto& tri = mesh.boundary_faces[f];
    os << f + 1 << ' ' << tri[0] + 1 << ' ' << tri[1] + 1 << ' ' << tri[2] + 1 << ' '
       << mesh.boundary_face_marker[f] << '\n';
  }
  return os.str();
}

}  // namespace

SolidRegions find_solid_regions(const TriangleMesh& mesh) {
  if (mesh.triangles.empty())
    throw InvalidInputError("find_solid_regions: the mesh has no triangle");
  check_indices_and_coordinates(mesh, "find_solid_regions");
  const MeshTopology topology = analyze_topology(mesh);
  SolidRegions r;
  r.component_of_triangle = component_ids(mesh);
  const std::size_t ncomp = topology.components.size();
  std::vector<std::vector<std::uint32_t>> triangles(ncomp);
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    triangles[r.component_of_triangle[t]].push_back(t);

  // inside[a][b]: component a is inside component b (tested at a vertex of a).
  std::vector<Box3> box(ncomp);
  for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t v : mesh.triangles[t])
      box[r.component_of_triangle[t]].extend(mesh.vertices[v]);
  std::vector<std::vector<char>> inside(ncomp, std::vector<char>(ncomp, 0));
  for (std::size_t a = 0; a < ncomp; ++a) {
    const Vec3& probe = mesh.vertices[mesh.triangles[triangles[a].front()][0]];
    for (std::size_t b = 0; b < ncomp; ++b)
      if (a != b && box[b].contains(probe))
        inside[a][b] = is_inside_closed_surface(mesh, triangles[b], probe) ? 1 : 0;
  }
  // The depth is the number of components around; the parent is the one around with the
  // largest depth (the innermost).
  r.depth.assign(ncomp, 0);
  r.parent.assign(ncomp, -1);
  for (std::size_t a = 0; a < ncomp; ++a)
    for (std::size_t b = 0; b < ncomp; ++b) r.depth[a] += inside[a][b];
  for (std::size_t a = 0; a < ncomp; ++a)
    for (std::size_t b = 0; b < ncomp; ++b)
      if (inside[a][b] && (r.parent[a] < 0 || r.depth[b] > r.depth[r.parent[a]]))
        r.parent[a] = static_cast<int>(b);

  // The inner point of c: tried a little inside its largest triangles in turn, until one is
  // confirmed by exact ray parity inside c and outside the components directly inside c.
  // The first is almost always right; the check guards against a ray test that rounded a
  // nearby triangle away.
  constexpr std::size_t kCandidates = 16;
  r.inner_point.resize(ncomp);
  for (std::uint32_t c = 0; c < ncomp; ++c) {
    std::vector<std::pair<double, std::uint32_t>> by_area;
    for (std::uint32_t t : triangles[c]) {
      const auto& tri = mesh.triangles[t];
      by_area.emplace_back(-norm(cross(mesh.vertices[tri[1]] - mesh.vertices[tri[0]],
                                       mesh.vertices[tri[2]] - mesh.vertices[tri[0]])),
                           t);
    }
    const std::size_t n = std::min(kCandidates, by_area.size());
    std::partial_sort(by_area.begin(), by_area.begin() + n, by_area.end());
    const bool inside_out = topology.components[c].signed_volume < 0.0;
    r.inner_point[c] = point_inside_at(mesh, by_area[0].second, inside_out);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 p = point_inside_at(mesh, by_area[k].second, inside_out);
      bool good = is_inside_closed_surface(mesh, triangles[c], p);
      for (std::uint32_t child = 0; good && child < ncomp; ++child)
        if (r.parent[child] == static_cast<int>(c))
          good = !is_inside_closed_surface(mesh, triangles[child], p);
      if (good) {
        r.inner_point[c] = p;
        break;
      }
    }
    (r.depth[c] % 2 == 0 ? r.region_components : r.hole_components).push_back(c);
  }
  return r;
}

bool is_export_surface_extension(const std::string& path) {
  const std::string ext = lowercase_extension(path);
  return ext == ".poly" || ext == ".smesh" || ext == ".mesh" || ext == ".vtp" || ext == ".msh";
}

bool is_tet_mesh_extension(const std::string& path) {
  const std::string ext = lowercase_extension(path);
  return ext == ".mesh" || ext == ".vtu" || ext == ".node" || ext == ".ele";
}

void write_surface(const std::string& path, const TriangleMesh& mesh) {
  if (!is_export_surface_extension(path))
    throw IoError("cannot write '" + path + "': not a .poly, .smesh, .mesh, .vtp or .msh file");
  check_mesh_writable(path, mesh);
  if (mesh.triangles.empty()) throw IoError("cannot write '" + path + "': the mesh is empty");
  write_surface(path, mesh, find_solid_regions(mesh));
}

void write_surface(const std::string& path, const TriangleMesh& mesh, const SolidRegions& regions) {
  const std::string ext = lowercase_extension(path);
  if (!is_export_surface_extension(path))
    throw IoError("cannot write '" + path + "': not a .poly, .smesh, .mesh, .vtp or .msh file");
  check_mesh_writable(path, mesh);
  if (regions.component_of_triangle.size() != mesh.triangles.size())
    throw IoError("cannot write '" + path + "': the regions were found on another mesh");
  std::string text;
  if (ext == ".poly" || ext == ".smesh")
    text = poly_text(mesh, regions, component_markers(regions), "component", ext == ".smesh");
  else if (ext == ".mesh")
    text = medit_surface_text(mesh, component_markers(regions), nullptr);
  else if (ext == ".vtp")
    text = vtp_text(mesh, regions.component_of_triangle, nullptr, nullptr);
  else
    text = msh_text(mesh, regions.component_of_triangle, regions.depth.size(), nullptr, nullptr);
  write_text_file_atomically(path, text);
}

std::optional<std::string> check_surface_labels(const TriangleMesh& mesh,
                                                const SurfaceLabels& labels) {
  const std::size_t nf = mesh.triangles.size();
  const std::size_t nv = mesh.vertices.size();
  if (labels.facet_patch.size() != nf)
    return "the labels give a patch to " + std::to_string(labels.facet_patch.size()) +
           " facets, but the mesh has " + std::to_string(nf) + " triangles";
  // Ids are written as id + 1 in int fields (Medit references, TetGen markers, Gmsh tags).
  constexpr std::size_t kMaxIds = INT_MAX - 1;
  if (labels.patches > kMaxIds) return "the labels have more patches than an int id holds";
  if (labels.curves.size() > kMaxIds) return "the labels have more curves than an int id holds";
  for (std::size_t t = 0; t < nf; ++t)
    if (labels.facet_patch[t] >= labels.patches)
      return "triangle " + std::to_string(t) + " has patch " +
             std::to_string(labels.facet_patch[t]) + ", but the labels have " +
             std::to_string(labels.patches) + " patches";
  const EdgeUses edges(mesh);
  for (std::size_t c = 0; c < labels.curves.size(); ++c) {
    const auto& curve = labels.curves[c];
    const std::string name = "curve " + std::to_string(c);
    if (curve.size() < 2)
      return name + " has " + std::to_string(curve.size()) + " vertices (fewer than two)";
    for (std::uint32_t v : curve)
      if (v >= nv)
        return name + " uses vertex " + std::to_string(v) + ", but the mesh has " +
               std::to_string(nv) + " vertices";
    for (std::size_t i = 0; i + 1 < curve.size(); ++i)
      if (edges.of(curve[i], curve[i + 1]).empty() || curve[i] == curve[i + 1])
        return name + " goes from vertex " + std::to_string(curve[i]) + " to vertex " +
               std::to_string(curve[i + 1]) + ", which is not an edge of the mesh";
  }
  // Curves meet at their ends only, as the curves of a piecewise-smooth complex meet at its
  // corners: Gmsh's curve entities are bounded by their end points, and a vertex inside a
  // curve is inside its curve's entity alone.
  constexpr std::size_t kNoCurve = std::numeric_limits<std::size_t>::max();
  std::vector<char> is_end(nv, 0);
  std::vector<std::size_t> inside(nv, kNoCurve);
  for (const auto& curve : labels.curves) is_end[curve.front()] = is_end[curve.back()] = 1;
  for (std::size_t c = 0; c < labels.curves.size(); ++c)
    for (std::size_t i = 1; i + 1 < labels.curves[c].size(); ++i) {
      const std::uint32_t v = labels.curves[c][i];
      const std::string passes =
          "curve " + std::to_string(c) + " passes through vertex " + std::to_string(v);
      if (is_end[v]) return passes + ", where a curve ends (curves meet at their ends only)";
      if (inside[v] == c) return passes + " twice";
      if (inside[v] != kNoCurve)
        return passes + ", which is inside curve " + std::to_string(inside[v]) +
               " too (curves meet at their ends only)";
      inside[v] = c;
    }
  return std::nullopt;
}

void write_surface(const std::string& path, const TriangleMesh& mesh,
                   const SurfaceLabels& labels) {
  if (!is_export_surface_extension(path))
    throw IoError("cannot write '" + path + "': not a .poly, .smesh, .mesh, .vtp or .msh file");
  check_mesh_writable(path, mesh);
  if (mesh.triangles.empty()) throw IoError("cannot write '" + path + "': the mesh is empty");
  if (const auto problem = check_surface_labels(mesh, labels))
    throw IoError("cannot write '" + path + "': " + *problem);
  const std::string ext = lowercase_extension(path);
  std::string text;
  if (ext == ".poly" || ext == ".smesh") {
    // find_solid_regions would take an open component's inside for a solid all the same.
    const MeshTopology topology = analyze_topology(mesh);
    if (topology.border_edges > 0)
      throw IoError("cannot write '" + path + "': the surface is open (" +
                    std::to_string(topology.border_edges) +
                    " border edges) and TetGen needs a closed surface to fill; write an open "
                    "surface as .mesh, .vtp or .msh");
    text = poly_text(mesh, find_solid_regions(mesh), patch_markers(labels), "patch",
                     ext == ".smesh");
  } else if (ext == ".mesh") {
    text = medit_surface_text(mesh, patch_markers(labels), &labels);
  } else {
    const EdgeUses edges(mesh);
    if (ext == ".vtp")
      text = vtp_text(mesh, component_ids(mesh), &labels, &edges);
    else
      text = msh_text(mesh, labels.facet_patch, labels.patches, &labels, &edges);
  }
  write_text_file_atomically(path, text);
}

std::vector<std::string> tet_mesh_files(const std::string& path) {
  const std::string ext = lowercase_extension(path);
  if (ext != ".node" && ext != ".ele") return {path};
  fs::path base(path);
  const std::string stem = base.replace_extension().string();
  return {stem + ".node", stem + ".ele", stem + ".face"};
}

void write_tet_mesh(const std::string& path, const TetMesh& mesh) {
  if (!is_tet_mesh_extension(path))
    throw IoError("cannot write '" + path + "': not a .mesh, .vtu, .node or .ele file");
  check_tet_mesh(path, mesh);
  const std::string ext = lowercase_extension(path);
  if (ext == ".mesh") return write_text_file_atomically(path, medit_tet_text(mesh));
  if (ext == ".vtu") return write_text_file_atomically(path, vtu_text(mesh));
  const std::vector<std::string> files = tet_mesh_files(path);
  const std::string texts[3] = {node_text(mesh), ele_text(mesh), face_text(mesh)};
  std::size_t written = 0;
  try {
    for (; written < files.size(); ++written)
      write_text_file_atomically(files[written], texts[written]);
  } catch (const IoError&) {
    std::error_code ec;
    for (std::size_t i = 0; i < written; ++i) fs::remove(files[i], ec);
    throw;
  }
}

}  // namespace rdmesh
