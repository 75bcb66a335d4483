// The checks of kinematics.hpp's checkPoints in time linear in the number of points (a hash set
// of the names instead of a comparison with every earlier point: 1e5 points took minutes), with
// the same errors in the same order. Used by the reader and the run loop; checkPoints itself is in
// a core header that every test includes, and can take the hash set when that header next changes.

#include "run_loop.hpp"

#include <mixedloop/errors.hpp>

#include <string_view>
#include <unordered_set>

namespace mixedloop {
namespace detail {

void checkPointsLinear(const Model& model, const std::vector<Point>& points)
{
  std::unordered_set<std::string_view> names;
  names.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const int index = static_cast<int>(i);
    if (p.name.empty()) throwModelError(Entity::Point, index, "point name is empty");
    if (!names.insert(p.name).second)
      throwModelError(Entity::Point, index, "duplicate point name '" + p.name + "'");
    if (p.link < 0 || p.link >= model.nlinks())
      throwModelError(Entity::Point, index, "point '" + p.name + "': no link " + std::to_string(p.link));
    if (!p.position.allFinite())
      throwModelError(Entity::Point, index, "point '" + p.name + "': position not finite");
  }
}

}  // namespace detail
}  // namespace mixedloop
