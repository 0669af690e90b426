#include <cmath>
#include <sstream>

#include "rdmesh/errors.h"
#include "rdmesh/mesh_surface.h"

namespace rdmesh {

const char* to_string(Status status) {
  switch (status) {
    case Status::Converged: return "converged";
    case Status::VertexLimitReached: return "vertex limit reached";
    case Status::Cancelled: return "cancelled";
    case Status::NotManifold: return "not a closed manifold";
    case Status::HausdorffNotMet: return "Hausdorff target not met";
  }
  return "unknown";
}

void validate_criteria(const Criteria& criteria, bool force) {
  if (!(criteria.facet_size > 0.0) || !std::isfinite(criteria.facet_size)) {
    std::ostringstream msg;
    msg << "the facet size must be a positive length (got " << criteria.facet_size << ")";
    throw CriteriaError(msg.str());
  }
  if (criteria.facet_size_field && criteria.facet_size_field->max() != criteria.facet_size) {
    std::ostringstream msg;
    msg << "with a size field the facet size must be the field's largest value ("
        << criteria.facet_size_field->max() << "), got " << criteria.facet_size;
    throw CriteriaError(msg.str());
  }
  const double a = criteria.facet_angle_deg;
  if (!(a >= 0.0) || !std::isfinite(a)) {
    std::ostringstream msg;
    msg << "the facet angle must be between 0 and 30 degrees (got " << a << ")";
    throw CriteriaError(msg.str());
  }
  // Every triangle has an angle of at most 60 degrees, so no mesh can satisfy more.
  if (a >= 60.0) {
    std::ostringstream msg;
    msg << "no triangle has all its angles at or above " << a
        << " degrees (the smallest angle of a triangle is at most 60)";
    throw CriteriaError(msg.str());
  }
  if (a > 30.0 && !force) {
    std::ostringstream msg;
    msg << "a facet angle of " << a
        << " degrees is above 30, where refinement is not guaranteed to terminate "
           "(the inserted ball centre may come closer to the sample than the shortest edge); "
           "pass --force to try anyway";
    throw CriteriaError(msg.str());
  }
  if (criteria.facet_distance &&
      (!(*criteria.facet_distance > 0.0) || !std::isfinite(*criteria.facet_distance))) {
    std::ostringstream msg;
    msg << "the facet distance must be a positive length (got " << *criteria.facet_distance
        << ")";
    throw CriteriaError(msg.str());
  }
  const std::optional<double>& h = criteria.facet_hausdorff;
  if (h && (!(*h > 0.0) || !std::isfinite(*h))) {
    std::ostringstream msg;
    msg << "the Hausdorff target must be a positive length (got " << *h << ")";
    throw CriteriaError(msg.str());
  }
}

std::size_t estimate_vertex_count(double area, double facet_size) {
  // An equilateral triangle of circumradius ε has area (3√3/4)ε²; a closed triangulation
  // has about twice as many triangles as vertices.
  const double per_vertex = 2.0 * (3.0 * std::sqrt(3.0) / 4.0) * facet_size * facet_size;
  const double n = area / per_vertex;
  if (!(n < 1e18)) return static_cast<std::size_t>(1e18);
  return static_cast<std::size_t>(std::ceil(n));
}

std::size_t default_vertex_budget(std::size_t estimate) {
  const std::size_t budget = std::max<std::size_t>(50'000, estimate > kMaxDefaultVertices / 20
                                                               ? kMaxDefaultVertices
                                                               : 20 * estimate);
  return std::min(budget, kMaxDefaultVertices);
}

}  // namespace rdmesh
