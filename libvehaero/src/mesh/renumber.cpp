#include "vehaero/mesh/renumber.hpp"

#include <algorithm>
#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/graph/cuthill_mckee_ordering.hpp>
#include <boost/property_map/property_map.hpp>
#include <utility>

#include "vehaero/core/error.hpp"
#include "vehaero/mesh/dual_geometry.hpp"

namespace vehaero::mesh {

std::vector<Index> reverse_cuthill_mckee(const Mesh& mesh) {
  const Index n = mesh.num_nodes();
  // Both directions of every edge: a directed CSR graph whose out-edges are all neighbours
  // (compact: two integers per edge end, against a linked edge list for an undirected graph).
  std::vector<std::pair<Index, Index>> arcs;
  const auto edges = build_edges(mesh);
  arcs.reserve(2 * edges.size());
  for (const auto& e : edges) {
    arcs.emplace_back(e[0], e[1]);
    arcs.emplace_back(e[1], e[0]);
  }
  using Graph = boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, boost::no_property,
                                                   boost::no_property, Index, Index>;
  const Graph graph(boost::edges_are_unsorted_multi_pass, arcs.begin(), arcs.end(), n);
  arcs = {};
  const auto index = boost::get(boost::vertex_index, graph);
  std::vector<boost::default_color_type> colour(static_cast<std::size_t>(n));
  std::vector<Index> degree(static_cast<std::size_t>(n));
  for (Index v = 0; v < n; ++v)
    degree[static_cast<std::size_t>(v)] = static_cast<Index>(boost::out_degree(v, graph));
  // Cuthill–McKee order written back to front = the reverse order: order[k] is the old node
  // that gets number k.
  std::vector<Index> order(static_cast<std::size_t>(n));
  boost::cuthill_mckee_ordering(graph, order.rbegin(),
                                boost::make_iterator_property_map(colour.begin(), index),
                                boost::make_iterator_property_map(degree.begin(), index));
  std::vector<Index> new_of_old(static_cast<std::size_t>(n));
  for (Index k = 0; k < n; ++k) new_of_old[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])] = k;
  return new_of_old;
}

void renumber_nodes(Mesh& mesh, const std::vector<Index>& new_of_old) {
  const Index n = mesh.num_nodes();
  require(static_cast<Index>(new_of_old.size()) == n, "renumber_nodes: {} new numbers for a mesh of {} nodes",
          new_of_old.size(), n);
  std::vector<bool> taken(static_cast<std::size_t>(n), false);
  for (Index old = 0; old < n; ++old) {
    const Index k = new_of_old[static_cast<std::size_t>(old)];
    require(k >= 0 && k < n, "renumber_nodes: node {} would become {}, outside 0 .. {}", old, k, n - 1);
    require(!taken[static_cast<std::size_t>(k)],
            "renumber_nodes: node {} would become {}, which is taken twice", old, k);
    taken[static_cast<std::size_t>(k)] = true;
  }
  for (const auto& [nodes, what] :
       {std::pair{&mesh.element_nodes, "an element"}, {&mesh.face_nodes, "a boundary face"}})
    for (const Index node : *nodes)
      require(node >= 0 && node < n, "renumber_nodes: {} refers to node {}, outside 0 .. {}", what, node,
              n - 1);
  std::vector<Vec3> points(mesh.points.size());
  for (Index old = 0; old < n; ++old)
    points[static_cast<std::size_t>(new_of_old[static_cast<std::size_t>(old)])] =
        mesh.points[static_cast<std::size_t>(old)];
  mesh.points = std::move(points);
  for (auto& node : mesh.element_nodes) node = new_of_old[static_cast<std::size_t>(node)];
  for (auto& node : mesh.face_nodes) node = new_of_old[static_cast<std::size_t>(node)];
}

Index node_bandwidth(const Mesh& mesh) {
  Index width = 0;
  for (const auto& e : build_edges(mesh)) width = std::max(width, e[1] - e[0]);
  return width;
}

}  // namespace vehaero::mesh
