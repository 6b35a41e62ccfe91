#include "mesh/tet_mesh.h"

#include <cmath>

namespace tetscan {

double Field::scalar(size_t i) const {
    if (components == 1) return values[i];
    double sum = 0;
    for (int c = 0; c < components; ++c) {
        double v = values[i * size_t(components) + size_t(c)];
        sum += v * v;
    }
    return std::sqrt(sum);
}

BBox TetMesh::bounds() const {
    BBox b;
    for (size_t i = 0; i < x.size(); ++i) b.extend({x[i], y[i], z[i]});
    return b;
}

const Field *TetMesh::findField(const std::string &name) const {
    if (name.empty()) {
        if (!pointFields.empty()) return &pointFields.front();
        if (!cellFields.empty()) return &cellFields.front();
        return nullptr;
    }
    for (const Field &f : pointFields)
        if (f.name == name) return &f;
    for (const Field &f : cellFields)
        if (f.name == name) return &f;
    return nullptr;
}

} // namespace tetscan
