// loadMesh: assimp import, every sub-mesh merged in the file's frame, scaled; cached.
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <filesystem>
#include <map>
#include <mutex>
#include <system_error>
#include <tuple>

#include "weave/geometry/shape.h"

namespace weave::geometry {
namespace {

namespace fs = std::filesystem;

void appendNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& X_parent,
                const Vector3d& scale, TriangleMesh& out) {
  const aiMatrix4x4 X = X_parent * node.mTransformation;
  // A mirroring scale turns triangles inside out; keep them consistently wound.
  const bool flip = scale.x() * scale.y() * scale.z() * X.Determinant() < 0.0;
  for (unsigned k = 0; k < node.mNumMeshes; ++k) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[k]];
    const int base = static_cast<int>(out.vertices_m.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = X * mesh.mVertices[v];
      out.vertices_m.emplace_back(scale.x() * p.x, scale.y() * p.y, scale.z() * p.z);
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left by the triangulation
      const int a = base + static_cast<int>(face.mIndices[0]);
      int b = base + static_cast<int>(face.mIndices[1]);
      int c = base + static_cast<int>(face.mIndices[2]);
      if (a == b || b == c || a == c) continue;
      if (flip) std::swap(b, c);
      out.triangles.push_back({a, b, c});
    }
  }
  for (unsigned i = 0; i < node.mNumChildren; ++i)
    appendNode(scene, *node.mChildren[i], X, scale, out);
}

std::shared_ptr<const TriangleMesh> importMesh(const std::string& path, const Vector3d& scale) {
  Assimp::Importer importer;
  // Only positions and faces are needed: dropping the other components lets
  // JoinIdenticalVertices merge vertices that differ only by normal (every STL vertex).
  importer.SetPropertyInteger(
      AI_CONFIG_PP_RVC_FLAGS,
      aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS | aiComponent_COLORS |
          aiComponent_TEXCOORDS | aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS |
          aiComponent_TEXTURES | aiComponent_LIGHTS | aiComponent_CAMERAS | aiComponent_MATERIALS);
  // Collada files are z-up in ROS; assimp would otherwise rotate them to its y-up convention.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_RemoveComponent);
  if (!scene) throw GeometryError("cannot load mesh '" + path + "': " + importer.GetErrorString());
  if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || !scene->mRootNode)
    throw GeometryError("cannot load mesh '" + path + "': incomplete scene");

  auto mesh = std::make_shared<TriangleMesh>();
  appendNode(*scene, *scene->mRootNode, aiMatrix4x4(), scale, *mesh);
  if (mesh->triangles.empty())
    throw GeometryError("cannot load mesh '" + path + "': it has no triangles");
  return mesh;
}

struct CacheEntry {
  fs::file_time_type mtime;
  std::uintmax_t size = 0;
  std::weak_ptr<const TriangleMesh> mesh;
};

}  // namespace

std::shared_ptr<const TriangleMesh> loadMesh(const std::string& path, const Vector3d& scale) {
  std::error_code ec;
  const fs::path p(path);
  if (!fs::is_regular_file(p, ec))
    throw GeometryError("cannot load mesh '" + path + "': no such file");
  const std::string key_path = fs::absolute(p, ec).lexically_normal().string();
  const fs::file_time_type mtime = fs::last_write_time(p, ec);
  const std::uintmax_t size = fs::file_size(p, ec);

  // Meshes are shared by every body that uses the file at that scale while one is alive; a file
  // rewritten since (other time or size) is read again.
  static std::mutex mutex;
  static std::map<std::tuple<std::string, double, double, double>, CacheEntry> cache;
  const auto key = std::make_tuple(key_path, scale.x(), scale.y(), scale.z());
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(key);
    if (it != cache.end() && it->second.mtime == mtime && it->second.size == size)
      if (auto mesh = it->second.mesh.lock()) return mesh;
  }
  // Import outside the lock: two threads may read the same file once each, which is harmless.
  std::shared_ptr<const TriangleMesh> mesh = importMesh(path, scale);
  std::lock_guard<std::mutex> lock(mutex);
  cache[key] = CacheEntry{mtime, size, mesh};
  return mesh;
}

}  // namespace weave::geometry
