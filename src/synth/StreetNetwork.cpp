#include "synth/StreetNetwork.hpp"

#include <algorithm>
#include <queue>

#include "core/Error.hpp"
#include "synth/Rng.hpp"

namespace lcpr::synth {
namespace {

constexpr double kMargin = 40.0;  // metres kept free of streets at the city border

// Grid line positions along one axis: irregular spacings around the style's mean.
std::vector<double> gridLines(const CityStyle& style, Rng& rng) {
  std::vector<double> lines;
  double p = kMargin + rng.uniform(0.0, 0.3 * style.block_mean);
  while (p < style.size - kMargin) {
    lines.push_back(p);
    p += style.block_mean * rng.uniform(1.0 - style.block_jitter, 1.0 + style.block_jitter);
  }
  return lines;
}

struct Edge {
  int a, b;
  bool major;
  bool dropped = false;
};

bool connected(int num_nodes, const std::vector<Edge>& edges) {
  std::vector<std::vector<int>> adj(num_nodes);
  for (const Edge& e : edges)
    if (!e.dropped) {
      adj[e.a].push_back(e.b);
      adj[e.b].push_back(e.a);
    }
  std::vector<char> seen(num_nodes, 0);
  std::queue<int> q;
  q.push(0);
  seen[0] = 1;
  int count = 1;
  while (!q.empty()) {
    const int n = q.front();
    q.pop();
    for (int m : adj[n])
      if (!seen[m]) {
        seen[m] = 1;
        ++count;
        q.push(m);
      }
  }
  return count == num_nodes;
}

// Leaves out random minor streets while every junction keeps two streets and the graph stays
// connected: merged blocks of irregular shape.
void dropEdges(int num_nodes, std::vector<Edge>& edges, double p, Rng& rng) {
  std::vector<int> degree(num_nodes, 0);
  for (const Edge& e : edges) {
    ++degree[e.a];
    ++degree[e.b];
  }
  for (Edge& e : edges) {
    if (e.major || !rng.chance(p) || degree[e.a] <= 2 || degree[e.b] <= 2) continue;
    e.dropped = true;
    if (!connected(num_nodes, edges)) {
      e.dropped = false;
      continue;
    }
    --degree[e.a];
    --degree[e.b];
  }
}

// A quadratic Bezier from a to b bulging sideways, sampled about every 3 m.
std::vector<Vec2> curvedCentreline(Vec2 a, Vec2 b, double bulge) {
  const Vec2 mid = (a + b) * 0.5;
  const Vec2 ctrl = mid + (b - a).left() * bulge;
  const int n = std::max(8, static_cast<int>((b - a).norm() / 3.0));
  std::vector<Vec2> pts;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    pts.push_back(a * ((1 - t) * (1 - t)) + ctrl * (2 * (1 - t) * t) + b * (t * t));
  }
  return pts;
}

}  // namespace

StreetNetwork StreetNetwork::generate(const CityStyle& style, std::uint64_t seed) {
  Rng rng(hashOf(seed, 0x5747ull));
  const std::vector<double> xs = gridLines(style, rng), ys = gridLines(style, rng);
  if (xs.size() < 3 || ys.size() < 3)
    throw Error("synth: city size " + std::to_string(style.size) +
                " m is too small for a street grid (needs at least 3 x 3 junctions)");
  const int nx = static_cast<int>(xs.size()), ny = static_cast<int>(ys.size());

  StreetNetwork net;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      RoadNode node;
      node.position = {xs[i] + rng.uniform(-1, 1) * style.node_jitter,
                       ys[j] + rng.uniform(-1, 1) * style.node_jitter};
      net.nodes.push_back(node);
    }
  const int major_x = rng.integer(0, style.major_every - 1), major_y = rng.integer(0, style.major_every - 1);
  std::vector<Edge> edges;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int id = j * nx + i;
      if (i + 1 < nx) edges.push_back({id, id + 1, j % style.major_every == major_y});
      if (j + 1 < ny) edges.push_back({id, id + nx, i % style.major_every == major_x});
    }
  dropEdges(nx * ny, edges, style.drop_edge, rng);

  for (const Edge& e : edges) {
    if (e.dropped) continue;
    Road road;
    road.from = e.a;
    road.to = e.b;
    road.major = e.major;
    road.lanes_per_direction = e.major ? 2 : 1;
    road.parking = !e.major && rng.chance(style.parking_chance);
    road.sidewalk = style.sidewalk * rng.uniform(0.85, 1.15);
    const Vec2 a = net.nodes[e.a].position, b = net.nodes[e.b].position;
    if (!e.major && rng.chance(style.curve_edge)) {
      road.curved = true;
      road.points = curvedCentreline(a, b, style.curve_bulge * (rng.chance(0.5) ? 1.0 : -1.0));
    } else {
      road.points = {a, b};
    }
    road.computeArc();
    const int index = static_cast<int>(net.roads.size());
    net.nodes[e.a].roads.push_back(index);
    net.nodes[e.b].roads.push_back(index);
    net.roads.push_back(std::move(road));
  }
  for (RoadNode& node : net.nodes) {
    double hw = 0.0;
    for (int r : node.roads) hw = std::max(hw, net.roads[r].halfWidth());
    node.radius = hw + 1.0;
  }
  return net;
}

}  // namespace lcpr::synth
