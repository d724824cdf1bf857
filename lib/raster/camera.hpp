#pragma once
// Cameras and lights' projections: right-handed world, up +Y, OpenGL clip space.

#include <glm/glm.hpp>

namespace texgraph {

struct Camera {
    glm::vec3 position{0.0f, 0.8f, 3.2f};
    glm::vec3 target{0.0f, 0.0f, 0.0f};
    float fov_deg = 40.0f;  // vertical field of view
    float near_plane = 0.01f;
    float far_plane = 100.0f;
};

/// World to eye: the eye at `position` looking at `target`, +Y up (or +Z when the view is
/// straight up or down). Eye space looks down -Z.
glm::dmat4 view_matrix(glm::dvec3 eye, glm::dvec3 target);
/// OpenGL's perspective projection (the lecture's matrix, with the near and far planes
/// mapped to NDC z = -1 and +1); `aspect` is width / height.
glm::dmat4 perspective_matrix(double fov_deg, double aspect, double near_plane, double far_plane);
/// World to clip for the camera and a width / height aspect.
glm::dmat4 camera_matrix(const Camera& camera, double aspect);

}  // namespace texgraph
