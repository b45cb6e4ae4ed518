#include "app/demo_scene.h"

namespace porescale::app {

// Gravity deposition of 2,100 frictional Hertz-Mindlin spheres into a 12 x 12 mm box, then
// one-dimensional compression by a stress-controlled lid (servo to 5 kPa) that approaches at
// up to 0.1 m/s: the first stage of an oedometer test.  Well under a minute on 2 cores.
const std::string& demo_scene() {
  static const std::string text = R"(# porelab demo: deposition and servo-controlled compression of a granular pack
[run]
name = "demo: deposition and 5 kPa servo compression"
seed = 2026
duration = "0.25 s"
safety = 0.2

[output]
frames = 15

[gravity]
acceleration = [0, 0, "-9.81 m/s^2"]

[damping]
local = 0.3

[contact]
law = "hertz_mindlin"

[[material]]
name = "sand"
density = "2650 kg/m^3"
youngs = "100 MPa"
poisson = 0.3
friction = 0.5
restitution = 0.5

[particles]
source = "lattice"
lattice = "simple_cubic"
radius = "0.5 mm"
spacing = "1.12 mm"
jitter = "0.05 mm"
min = ["0.05 mm", "0.05 mm", "0.05 mm"]
max = ["11.95 mm", "11.95 mm", "24 mm"]

[[wall]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]

[[wall]]
name = "x0"
type = "plane"
point = [0, 0, 0]
normal = [1, 0, 0]

[[wall]]
name = "x1"
type = "plane"
point = ["12 mm", 0, 0]
normal = [-1, 0, 0]

[[wall]]
name = "y0"
type = "plane"
point = [0, 0, 0]
normal = [0, 1, 0]

[[wall]]
name = "y1"
type = "plane"
point = [0, "12 mm", 0]
normal = [0, -1, 0]

[[wall]]
name = "lid"
type = "plane"
point = ["6 mm", "6 mm", "26 mm"]
normal = [0, 0, -1]
size = ["12 mm", "12 mm"]
axis = [1, 0, 0]
servo = { stress = "5 kPa", max_velocity = "0.1 m/s" }
)";
  return text;
}

}  // namespace porescale::app
