#include "raster/camera.hpp"

#include <cmath>

namespace texgraph {

glm::dmat4 view_matrix(glm::dvec3 eye, glm::dvec3 target) {
    const glm::dvec3 f = glm::normalize(target - eye);
    glm::dvec3 up(0.0, 1.0, 0.0);
    if (std::abs(glm::dot(f, up)) > 0.999999) up = glm::dvec3(0.0, 0.0, f.y > 0 ? 1.0 : -1.0);
    const glm::dvec3 s = glm::normalize(glm::cross(f, up));
    const glm::dvec3 u = glm::cross(s, f);
    glm::dmat4 m(1.0);
    m[0][0] = s.x, m[1][0] = s.y, m[2][0] = s.z;
    m[0][1] = u.x, m[1][1] = u.y, m[2][1] = u.z;
    m[0][2] = -f.x, m[1][2] = -f.y, m[2][2] = -f.z;
    m[3][0] = -glm::dot(s, eye);
    m[3][1] = -glm::dot(u, eye);
    m[3][2] = glm::dot(f, eye);
    return m;
}

glm::dmat4 perspective_matrix(double fov_deg, double aspect, double n, double f) {
    const double t = 1.0 / std::tan(fov_deg * 3.14159265358979323846 / 360.0);
    glm::dmat4 m(0.0);
    m[0][0] = t / aspect;
    m[1][1] = t;
    m[2][2] = -(f + n) / (f - n);      // the lecture's a
    m[3][2] = -2.0 * f * n / (f - n);  // the lecture's b
    m[2][3] = -1.0;
    return m;
}

glm::dmat4 camera_matrix(const Camera& c, double aspect) {
    return perspective_matrix(c.fov_deg, aspect, c.near_plane, c.far_plane) *
           view_matrix(glm::dvec3(c.position), glm::dvec3(c.target));
}

}  // namespace texgraph
