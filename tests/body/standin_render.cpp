// genzi_standin_render OUT_DIR: poses the stand-in body (plain LBS, standin_lbs.h) in six poses and writes
// OUT_DIR/<pose>.png, each a front three-quarter and a side view. A small z-buffer rasteriser with OpenCV
// stands in for the project renderer, which did not exist when the stand-in was made; it is a tool for
// looking at the body (docs/standin/), not part of the library.
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "genzi/body/standin.h"
#include "standin_lbs.h"

namespace {

using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using genzi::NpzArchive;

constexpr double kPi = 3.14159265358979323846;

struct Mesh {
  std::vector<Vector3d> vertices;
  std::vector<std::array<int, 3>> faces;
};

cv::Mat rasterise(const Mesh& mesh, const Vector3d& eye, const Vector3d& target, int width, int height, double fov_deg) {
  const Vector3d up(0, 1, 0);
  const Vector3d f = (target - eye).normalized(), r = f.cross(up).normalized(), u = r.cross(f);
  const double focal = 0.5 * height / std::tan(0.5 * fov_deg * kPi / 180);
  std::vector<Vector3d> normals(mesh.vertices.size(), Vector3d::Zero()), screen(mesh.vertices.size());
  for (const auto& t : mesh.faces) {
    const Vector3d n = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    for (const int v : t) normals[static_cast<std::size_t>(v)] += n;
  }
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    normals[i].normalize();
    const Vector3d d = mesh.vertices[i] - eye;
    const double z = d.dot(f);
    screen[i] = {0.5 * width + focal * d.dot(r) / z, 0.5 * height - focal * d.dot(u) / z, z};
  }
  cv::Mat image(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    const double g = 0.9 - 0.25 * y / height;
    image.row(y).setTo(cv::Scalar(255 * g, 245 * g, 235 * g));
  }
  std::vector<double> depth(static_cast<std::size_t>(width * height), std::numeric_limits<double>::infinity());
  const Vector3d key = (-f + 0.6 * u + 0.4 * r).normalized(), fill = (-f - 0.3 * r).normalized();
  for (const auto& t : mesh.faces) {
    const Vector3d &a = screen[static_cast<std::size_t>(t[0])], &b = screen[static_cast<std::size_t>(t[1])],
                   &c = screen[static_cast<std::size_t>(t[2])];
    if (a.z() <= 0 || b.z() <= 0 || c.z() <= 0) continue;
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (std::abs(area) < 1e-12) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(width - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(height - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w0 = ((b.x() - px) * (c.y() - py) - (b.y() - py) * (c.x() - px)) / area;
        const double w1 = ((c.x() - px) * (a.y() - py) - (c.y() - py) * (a.x() - px)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * a.z() + w1 * b.z() + w2 * c.z();
        double& zb = depth[static_cast<std::size_t>(y * width + x)];
        if (z >= zb) continue;
        zb = z;
        Vector3d n = (w0 * normals[static_cast<std::size_t>(t[0])] + w1 * normals[static_cast<std::size_t>(t[1])] +
                      w2 * normals[static_cast<std::size_t>(t[2])]).normalized();
        if (n.dot(f) > 0) n = -n;
        const double shade = 0.25 + 0.6 * std::max(0.0, n.dot(key)) + 0.25 * std::max(0.0, n.dot(fill));
        image.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(255 * shade * 0.58),
                                              cv::saturate_cast<uchar>(255 * shade * 0.68),
                                              cv::saturate_cast<uchar>(255 * shade * 0.85));
      }
  }
  return image;
}

Vector3d axis_angle(const Matrix3d& r) {
  const AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}
Matrix3d rot(const Vector3d& axis, double angle) { return AngleAxisd(angle, axis.normalized()).toRotationMatrix(); }
const Vector3d X = Vector3d::UnitX(), Y = Vector3d::UnitY(), Z = Vector3d::UnitZ();

// Joint indices (SMPL-X order).
enum { pelvis = 0, l_hip = 1, r_hip = 2, spine1 = 3, l_knee = 4, r_knee = 5, spine2 = 6, l_ankle = 7, r_ankle = 8,
       neck = 12, l_collar = 13, r_collar = 14, head = 15, l_shoulder = 16, r_shoulder = 17, l_elbow = 18, r_elbow = 19 };

struct NamedPose {
  const char* name;
  std::vector<std::pair<int, Matrix3d>> rotations;
};

std::vector<NamedPose> poses() {
  return {
      {"t_pose", {}},
      {"sitting",
       {{l_hip, rot(X, -1.45)}, {r_hip, rot(X, -1.45)}, {l_knee, rot(X, 1.5)}, {r_knee, rot(X, 1.5)},
        {l_shoulder, rot(Z, -1.2)}, {r_shoulder, rot(Z, 1.2)}, {l_elbow, rot(Y, -0.9)}, {r_elbow, rot(Y, 0.9)}}},
      {"lying",
       {{pelvis, rot(X, -kPi / 2)}, {l_shoulder, rot(Z, -0.9)}, {r_shoulder, rot(Z, 0.9)}, {l_knee, rot(X, 0.25)},
        {r_knee, rot(X, 0.1)}, {l_hip, rot(Z, 0.1)}, {r_hip, rot(Z, -0.1)}}},
      {"walking",
       {{l_hip, rot(X, -0.45)}, {r_hip, rot(X, 0.3)}, {l_knee, rot(X, 0.15)}, {r_knee, rot(X, 0.55)},
        {r_ankle, rot(X, -0.2)}, {l_shoulder, rot(X, 0.35) * rot(Z, -1.3)}, {r_shoulder, rot(X, -0.35) * rot(Z, 1.3)},
        {l_elbow, rot(Y, -0.3)}, {r_elbow, rot(Y, 0.5)}}},
      {"reaching_up",
       {{l_collar, rot(Z, 0.3)}, {r_collar, rot(Z, -0.3)}, {l_shoulder, rot(Z, 1.05)}, {r_shoulder, rot(Z, -1.05)},
        {l_elbow, rot(Y, -0.15)}, {r_elbow, rot(Y, 0.15)},
        {spine2, rot(X, -0.1)}, {neck, rot(X, -0.15)}, {head, rot(X, -0.2)}}},
      {"crouching",
       {{l_hip, rot(X, -2.0) * rot(Z, 0.15)}, {r_hip, rot(X, -2.0) * rot(Z, -0.15)}, {l_knee, rot(X, 2.3)},
        {r_knee, rot(X, 2.3)}, {l_ankle, rot(X, -0.35)}, {r_ankle, rot(X, -0.35)}, {spine1, rot(X, 0.3)},
        {spine2, rot(X, 0.2)}, {l_shoulder, rot(Y, -1.2)}, {r_shoulder, rot(Y, 1.2)}, {l_elbow, rot(Y, -0.4)},
        {r_elbow, rot(Y, 0.4)}}},
  };
}

std::vector<Vector3d> vec3s(const genzi::NdArray& a) {
  const std::vector<double> v = a.to_doubles();
  std::vector<Vector3d> out(v.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path out_dir = argv[1];
  std::filesystem::create_directories(out_dir);
  const NpzArchive model = genzi::body::make_standin_model();

  Mesh rest;
  rest.vertices = vec3s(model.at("v_template"));
  const std::vector<std::int64_t> f = model.at("f").to_ints();
  for (std::size_t i = 0; i < f.size(); i += 3)
    rest.faces.push_back({static_cast<int>(f[i]), static_cast<int>(f[i + 1]), static_cast<int>(f[i + 2])});
  const std::int64_t V = static_cast<std::int64_t>(rest.vertices.size());
  const std::vector<double> w = model.at("weights").to_doubles(), reg = model.at("J_regressor").to_doubles();
  Eigen::MatrixXd weights(V, 55);
  for (std::int64_t v = 0; v < V; ++v)
    for (int j = 0; j < 55; ++j) weights(v, j) = w[static_cast<std::size_t>(v * 55 + j)];
  std::vector<Vector3d> joints(55, Vector3d::Zero());
  for (int j = 0; j < 55; ++j)
    for (std::int64_t v = 0; v < V; ++v) joints[static_cast<std::size_t>(j)] += reg[static_cast<std::size_t>(j * V + v)] * rest.vertices[static_cast<std::size_t>(v)];
  std::vector<int> parents;
  for (const std::int64_t p : model.at("kintree_table").to_ints()) parents.push_back(parents.empty() ? -1 : static_cast<int>(p));
  parents.resize(55);
  const std::vector<double> mean_l = model.at("hands_meanl").to_doubles(), mean_r = model.at("hands_meanr").to_doubles();

  for (const NamedPose& pose : poses()) {
    std::vector<Vector3d> aa(55, Vector3d::Zero());
    for (int j = 0; j < 15; ++j) {  // the relaxed mean hands (smplx's flat_hand_mean = False)
      aa[static_cast<std::size_t>(25 + j)] = {mean_l[3 * j], mean_l[3 * j + 1], mean_l[3 * j + 2]};
      aa[static_cast<std::size_t>(40 + j)] = {mean_r[3 * j], mean_r[3 * j + 1], mean_r[3 * j + 2]};
    }
    for (const auto& [j, r] : pose.rotations) aa[static_cast<std::size_t>(j)] = axis_angle(r);
    Mesh posed = rest;
    posed.vertices = genzi::body::standin_test::pose_body(rest.vertices, weights, joints, parents, aa).vertices;
    Eigen::AlignedBox3d box;
    for (const Vector3d& p : posed.vertices) box.extend(p);
    const double extent = box.sizes().maxCoeff();
    const double distance = 1.25 * extent / (2 * std::tan(0.5 * 30 * kPi / 180)) + 0.5 * box.sizes().z();
    std::vector<cv::Mat> views;
    for (const double yaw : {30.0, 90.0}) {
      const double a = yaw * kPi / 180, pitch = 0.12;
      const Vector3d eye = box.center() + distance * Vector3d(std::sin(a) * std::cos(pitch), std::sin(pitch), std::cos(a) * std::cos(pitch));
      views.push_back(rasterise(posed, eye, box.center(), 480, 600, 30));
    }
    cv::Mat image;
    cv::hconcat(views, image);
    cv::putText(image, std::string("genzi stand-in body: ") + pose.name, {12, 28}, cv::FONT_HERSHEY_SIMPLEX, 0.7,
                cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    const std::filesystem::path path = out_dir / (std::string(pose.name) + ".png");
    if (!cv::imwrite(path.string(), image)) {
      std::fprintf(stderr, "could not write %s\n", path.string().c_str());
      return 1;
    }
    std::printf("%s\n", path.string().c_str());
  }
  return 0;
}
