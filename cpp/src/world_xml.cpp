#include "afford/world_xml.hpp"

#include <tinyxml2.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "afford/error.hpp"

namespace fs = std::filesystem;

namespace afford {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Where an attribute came from, for messages.
struct Origin {
  std::string file;
  int line = 0;
  std::string where() const { return file + ":" + std::to_string(line); }
};

[[noreturn]] void fail(const Origin& at, const std::string& what) { throw WorldFormatError(at.where() + ": " + what); }

// An element's attributes and shape children, detached from the document (templates are merged copies).
struct Attr {
  std::string value;
  Origin origin;
};
struct Node {
  std::string tag;
  Origin origin;
  std::map<std::string, Attr> attrs;
  std::vector<Node> shapes;  // <shape> children of an object or template
};

class Reader {
 public:
  Reader(const XmlLimits& limits, fs::path root) : limits_(limits), root_(std::move(root)) {}

  WorldSpec read_top(const std::string& text, const std::string& path) {
    tinyxml2::XMLDocument doc;
    const tinyxml2::XMLElement* top = parse(doc, text, path);
    if (std::string(top->Name()) != "world")
      fail({path, top->GetLineNum()}, "the root element must be <world>, got <" + std::string(top->Name()) + ">");
    read_children(top, path, true, 0);
    return std::move(spec_);
  }

 private:
  const tinyxml2::XMLElement* parse(tinyxml2::XMLDocument& doc, const std::string& text, const std::string& path) {
    if (text.size() > limits_.max_file_bytes)
      fail({path, 0}, "file is " + std::to_string(text.size()) + " bytes, over the limit of " +
                          std::to_string(limits_.max_file_bytes));
    check_utf8(text, path);
    if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS)
      fail({path, doc.ErrorLineNum()}, std::string("not well-formed XML: ") + doc.ErrorStr());
    // A document type declaration (<!DOCTYPE ...>, entities and all) has no place in a world file:
    // tinyxml2 keeps it as an unknown node and leaves its entities unexpanded (&lol9; became a name).
    for (const tinyxml2::XMLNode* n = doc.FirstChild(); n; n = n->NextSibling())
      if (n->ToUnknown())
        fail({path, n->GetLineNum()},
             "a <!" + std::string(n->Value()).substr(0, 7) +
                 "...> declaration: world files declare no document type or entities; expected <world> or "
                 "<library> after the optional <?xml ...?> line and comments");
    const tinyxml2::XMLElement* top = doc.RootElement();
    if (!top) fail({path, 1}, "no root element: expected <world> or <library>");
    check_depth(top, path, 1);
    return top;
  }

  // World files are UTF-8 (tinyxml2 passes any byte through): the first byte that does not start
  // or continue a well-formed, shortest-form UTF-8 character is refused with its line.
  static void check_utf8(const std::string& text, const std::string& path) {
    int line = 1;
    const auto* b = reinterpret_cast<const unsigned char*>(text.data());
    const size_t n = text.size();
    for (size_t i = 0; i < n;) {
      const unsigned c = b[i];
      int len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
      bool ok = len > 0 && i + len <= n && !(c == 0xC0 || c == 0xC1 || c > 0xF4);
      for (int k = 1; ok && k < len; ++k) ok = (b[i + k] & 0xC0) == 0x80;
      if (ok && len == 3) {
        const unsigned cp = ((c & 0x0F) << 12) | ((b[i + 1] & 0x3F) << 6) | (b[i + 2] & 0x3F);
        ok = cp >= 0x800 && !(cp >= 0xD800 && cp <= 0xDFFF);
      }
      if (ok && len == 4) {
        const unsigned cp =
            ((c & 0x07) << 18) | ((b[i + 1] & 0x3F) << 12) | ((b[i + 2] & 0x3F) << 6) | (b[i + 3] & 0x3F);
        ok = cp >= 0x10000 && cp <= 0x10FFFF;
      }
      if (!ok) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02X", c);
        fail({path, line}, std::string("not UTF-8: byte ") + hex + " at offset " + std::to_string(i) +
                               " (world files must be UTF-8)");
      }
      if (c == '\n') ++line;
      i += static_cast<size_t>(len);
    }
  }

  void check_depth(const tinyxml2::XMLElement* e, const std::string& path, int depth) {
    if (depth > limits_.max_element_depth)
      fail({path, e->GetLineNum()}, "elements nested " + std::to_string(depth) + " deep, over the limit of " +
                                        std::to_string(limits_.max_element_depth));
    for (const tinyxml2::XMLNode* n = e->FirstChild(); n; n = n->NextSibling()) {
      if (const auto* c = n->ToElement())
        check_depth(c, path, depth + 1);
      else if (const auto* t = n->ToText()) {
        const std::string s = t->Value();
        if (s.find_first_not_of(" \t\r\n") != std::string::npos)
          fail({path, t->GetLineNum()}, "unexpected text '" + s.substr(0, 40) + "' inside <" + e->Name() + ">");
      } else if (n->ToComment() || n->ToDeclaration()) {
      } else {
        fail({path, n->GetLineNum()}, "unexpected XML node inside <" + std::string(e->Name()) + ">");
      }
    }
  }

  // An element's attributes only.
  static Node detach_attrs_only(const tinyxml2::XMLElement* e, const std::string& path) {
    Node n;
    n.tag = e->Name();
    n.origin = {path, e->GetLineNum()};
    for (const tinyxml2::XMLAttribute* a = e->FirstAttribute(); a; a = a->Next())
      n.attrs[a->Name()] = {a->Value(), {path, a->GetLineNum()}};
    return n;
  }

  // An element's attributes and its <shape> children (the only children an element may have).
  static Node detach(const tinyxml2::XMLElement* e, const std::string& path) {
    Node n = detach_attrs_only(e, path);
    for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      if (std::string(c->Name()) != "shape")
        fail({path, c->GetLineNum()},
             "unknown element <" + std::string(c->Name()) + "> inside <" + n.tag + ">: expected <shape>");
      if (c->FirstChildElement()) fail({path, c->GetLineNum()}, "<shape> takes no child elements");
      n.shapes.push_back(detach(c, path));
    }
    return n;
  }

  void read_children(const tinyxml2::XMLElement* top, const std::string& path, bool is_world, int include_depth) {
    const std::string root_tag = top->Name();
    check_attrs(detach_attrs_only(top, path), {"version"});
    if (const char* v = top->Attribute("version"); v && std::string(v) != "1")
      fail({path, top->GetLineNum()}, "unsupported format version '" + std::string(v) + "': expected 1");
    for (const tinyxml2::XMLElement* e = top->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string tag = e->Name();
      const Origin at{path, e->GetLineNum()};
      if (tag == "include") {
        Node n = detach(e, path);
        check_attrs(n, {"file"});
        include(require(n, "file"), path, at, include_depth + 1);
      } else if (tag == "template") {
        Node n = detach(e, path);
        const std::string name = require(n, "name").value;
        if (templates_.count(name))
          fail(at, "template '" + name + "' is defined twice (first at " + templates_[name].origin.where() + ")");
        templates_[name] = n;
        read_object(n, true);  // validate it now, standing alone
      } else if (is_world && tag == "object") {
        Node n = detach(e, path);
        if (spec_.objects.size() >= limits_.max_objects)
          fail(at, "more than " + std::to_string(limits_.max_objects) + " objects");
        ObjectSpec o = read_object(n, false);
        if (!names_.insert(o.name).second) fail(at, "a second object named '" + o.name + "'");
        spec_.objects.push_back(std::move(o));
      } else if (is_world && tag == "robot") {
        Node n = detach(e, path);
        if (e->FirstChildElement()) fail(at, "<robot> takes no child elements");
        if (spec_.robot) fail(at, "a second <robot>: a world has at most one");
        check_attrs(n, {"x", "y", "yaw_deg", "yaw"});
        if (n.attrs.count("yaw_deg") && n.attrs.count("yaw"))
          fail(at, "<robot> takes 'yaw_deg' (degrees) or 'yaw' (radians), not both");
        RobotStart r;
        r.x = number(n, "x", 0.0, "metres");
        r.y = number(n, "y", 0.0, "metres");
        r.yaw = n.attrs.count("yaw") ? number(n, "yaw", 0.0, "radians") : number(n, "yaw_deg", 0.0, "degrees") * kDeg;
        if (std::abs(r.x) > limits_.max_extent || std::abs(r.y) > limits_.max_extent)
          fail(at, "robot position beyond " + std::to_string(limits_.max_extent) + " m");
        spec_.robot = r;
      } else if (is_world && tag == "physics") {
        Node n = detach(e, path);
        if (e->FirstChildElement()) fail(at, "<physics> takes no child elements");
        read_physics(n);
      } else {
        fail(at, "unknown element <" + tag + "> in <" + root_tag + ">: expected " +
                     (is_world ? "<physics>, <robot>, <include>, <template> or <object>" : "<include> or <template>"));
      }
    }
  }

  void include(const Attr& file, const std::string& from, const Origin& at, int depth) {
    if (depth > limits_.max_include_depth)
      fail(at, "includes nested " + std::to_string(depth) + " deep, over the limit of " +
                   std::to_string(limits_.max_include_depth));
    if (file.value.empty()) fail(file.origin, "include: 'file' must name a file");
    if (fs::path(file.value).is_absolute())
      fail(file.origin, "include: '" + file.value + "' is absolute: expected a path relative to the including file");
    std::error_code resolve_error;
    const fs::path target =
        fs::weakly_canonical(fs::absolute(fs::path(from).parent_path() / file.value, resolve_error), resolve_error);
    if (resolve_error)
      fail(file.origin, "include: cannot resolve '" + file.value + "' (" + resolve_error.message() + ")");
    const fs::path rel = target.lexically_relative(root_);
    if (rel.empty() || *rel.begin() == "..")
      fail(file.origin, "include: '" + file.value + "' escapes the world's folder " + root_.string());
    const std::string key = target.string();
    if (std::find(stack_.begin(), stack_.end(), key) != stack_.end())
      fail(file.origin, "include cycle: '" + file.value + "' is already being read");
    std::error_code ec;
    const auto size = fs::file_size(target, ec);
    if (ec) fail(file.origin, "include: cannot read '" + file.value + "' (" + ec.message() + ")");
    if (size > limits_.max_file_bytes)
      fail(file.origin, "include: '" + file.value + "' is " + std::to_string(size) + " bytes, over the limit of " +
                            std::to_string(limits_.max_file_bytes));
    std::ifstream in(target, std::ios::binary);
    std::stringstream buf;
    buf << in.rdbuf();
    stack_.push_back(key);
    tinyxml2::XMLDocument doc;
    const tinyxml2::XMLElement* top = parse(doc, buf.str(), key);
    if (std::string(top->Name()) != "library")
      fail({key, top->GetLineNum()},
           "an included file's root must be <library>, got <" + std::string(top->Name()) + ">");
    read_children(top, key, false, depth);
    stack_.pop_back();
  }

  // --- attributes

  static void check_attrs(const Node& n, std::initializer_list<const char*> allowed) {
    for (const auto& [name, a] : n.attrs) {
      bool ok = false;
      std::string list;
      for (const char* x : allowed) {
        ok = ok || name == x;
        list += (list.empty() ? "" : ", ") + std::string(x);
      }
      if (!ok) fail(a.origin, "unknown attribute '" + name + "' on <" + n.tag + ">: expected " + list);
    }
  }

  static const Attr& require(const Node& n, const std::string& name) {
    auto it = n.attrs.find(name);
    if (it == n.attrs.end()) fail(n.origin, "<" + n.tag + "> needs the attribute '" + name + "'");
    return it->second;
  }

  static std::vector<double> numbers(const Attr& a, const std::string& name, size_t count, const std::string& meaning) {
    std::vector<double> out;
    const char* p = a.value.c_str();
    while (true) {
      while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r' || *p == ',') ++p;
      if (!*p) break;
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(p, &end);
      if (end == p || !std::isfinite(v) || errno == ERANGE)
        fail(a.origin, "'" + name + "' must be " + std::to_string(count) + " finite number(s) (" + meaning +
                           "), got '" + a.value + "'");
      out.push_back(v);
      p = end;
      if (*p && *p != ' ' && *p != '\t' && *p != '\n' && *p != '\r' && *p != ',')
        fail(a.origin, "'" + name + "' must be " + std::to_string(count) + " finite number(s) (" + meaning +
                           "), got '" + a.value + "'");
    }
    if (out.size() != count)
      fail(a.origin, "'" + name + "' must be " + std::to_string(count) + " number(s) (" + meaning + "), got " +
                         std::to_string(out.size()) + " in '" + a.value + "'");
    return out;
  }

  static double number(const Node& n, const std::string& name, double fallback, const std::string& meaning = "") {
    auto it = n.attrs.find(name);
    if (it == n.attrs.end()) return fallback;
    return numbers(it->second, name, 1, meaning.empty() ? "a number" : meaning)[0];
  }

  double positive_length(const Node& n, const std::string& name) const {
    const Attr& a = require(n, name);
    const double v = numbers(a, name, 1, "metres")[0];
    if (!(v > 0) || v > limits_.max_extent)
      fail(a.origin, "'" + name + "' must be a positive length up to " + std::to_string(limits_.max_extent) +
                         " m, got '" + a.value + "'");
    return v;
  }

  Pose read_pose(const Node& n) const {
    Pose p;
    if (auto it = n.attrs.find("pos"); it != n.attrs.end()) {
      const auto v = numbers(it->second, "pos", 3, "x y z in metres");
      p.position = Eigen::Vector3d(v[0], v[1], v[2]);
      if (p.position.cwiseAbs().maxCoeff() > limits_.max_extent)
        fail(it->second.origin, "'pos' beyond " + std::to_string(limits_.max_extent) + " m");
    }
    int given = 0;
    for (const char* k : {"rpy_deg", "yaw_deg", "quat"}) given += n.attrs.count(k);
    if (given > 1) fail(n.origin, "<" + n.tag + "> takes at most one of 'rpy_deg', 'yaw_deg' and 'quat'");
    if (auto it = n.attrs.find("rpy_deg"); it != n.attrs.end()) {
      const auto v = numbers(it->second, "rpy_deg", 3, "roll pitch yaw in degrees");
      p = Pose::from_rpy(p.position, v[0] * kDeg, v[1] * kDeg, v[2] * kDeg);
    } else if (auto it2 = n.attrs.find("yaw_deg"); it2 != n.attrs.end()) {
      p = Pose::from_rpy(p.position, 0, 0, numbers(it2->second, "yaw_deg", 1, "degrees")[0] * kDeg);
    } else if (auto it3 = n.attrs.find("quat"); it3 != n.attrs.end()) {
      const auto v = numbers(it3->second, "quat", 4, "w x y z, a unit quaternion");
      if (!is_unit_quaternion(v[0], v[1], v[2], v[3])) {
        const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
        fail(it3->second.origin, "'quat' must be a unit quaternion (w x y z), its norm is " + std::to_string(norm));
      }
      p.orientation = Eigen::Quaterniond(v[0], v[1], v[2], v[3]);
    }
    return p;
  }

  Shape read_shape(const Node& n, const Attr& type_attr) const {
    Shape s;
    try {
      s.type = parse_shape_type(type_attr.value);
    } catch (const std::invalid_argument& e) {
      fail(type_attr.origin, e.what());
    }
    switch (s.type) {
      case ShapeType::Box: {
        const Attr& a = require(n, "size");
        const auto v = numbers(a, "size", 3, "x y z side lengths in metres");
        for (double x : v)
          if (!(x > 0) || x > limits_.max_extent)
            fail(a.origin, "'size' must be 3 positive lengths up to " + std::to_string(limits_.max_extent) +
                               " m, got '" + a.value + "'");
        s.dims = Eigen::Vector3d(v[0], v[1], v[2]);
        break;
      }
      case ShapeType::Sphere:
        s.dims = Eigen::Vector3d(positive_length(n, "radius"), 0, 0);
        break;
      default:
        s.dims = Eigen::Vector3d(positive_length(n, "radius"), positive_length(n, "length"), 0);
        break;
    }
    // A box has no radius; a sphere has no size or length; and so on.
    const std::set<std::string> dim_keys = {"size", "radius", "length"};
    for (const auto& [k, a] : n.attrs) {
      if (!dim_keys.count(k)) continue;
      const bool used = (s.type == ShapeType::Box && k == "size") || (s.type != ShapeType::Box && k == "radius") ||
                        ((s.type == ShapeType::Cylinder || s.type == ShapeType::Capsule) && k == "length");
      if (!used) fail(a.origin, "a " + type_attr.value + " takes no '" + k + "'");
    }
    return s;
  }

  // An <object> (optionally from a template) or a <template>, into a spec.
  ObjectSpec read_object(Node n, bool is_template) {
    static const std::initializer_list<const char*> kObjectAttrs = {
        "name",    "use",     "label", "shape", "size",    "radius",   "length", "pos",
        "rpy_deg", "yaw_deg", "quat",  "mass",  "density", "friction", "fixed",  "color"};
    static const std::initializer_list<const char*> kTemplateAttrs = {
        "name", "label", "shape", "size", "radius", "length", "mass", "density", "friction", "fixed", "color"};
    check_attrs(n, is_template ? kTemplateAttrs : kObjectAttrs);
    const std::string name = require(n, "name").value;
    if (name.empty()) fail(n.origin, "'name' must not be empty");
    if (!is_template && n.attrs.count("use")) {
      const Attr use = n.attrs["use"];
      auto it = templates_.find(use.value);
      if (it == templates_.end()) fail(use.origin, "no template named '" + use.value + "' (define it before use)");
      Node merged = it->second;
      for (auto& [k, a] : n.attrs)
        if (k != "use") merged.attrs[k] = a;
      if (!n.shapes.empty()) merged.shapes = n.shapes;
      // An object choosing its own shape drops the template's dimensions.
      if (n.attrs.count("shape"))
        for (const char* k : {"size", "radius", "length"})
          if (!n.attrs.count(k)) merged.attrs.erase(k);
      merged.tag = n.tag;
      merged.origin = n.origin;
      merged.attrs.erase("use");
      n = merged;
    }
    ObjectSpec o;
    o.name = name;
    if (auto it = n.attrs.find("label"); it != n.attrs.end()) o.label = it->second.value;
    const bool has_shape_attr = n.attrs.count("shape") > 0;
    if (has_shape_attr == !n.shapes.empty())
      fail(n.origin, "<" + n.tag + " name=\"" + name +
                         "\"> needs either a 'shape' attribute (basic object) or <shape> children (composite), not " +
                         (has_shape_attr ? "both" : "neither"));
    if (has_shape_attr) {
      o.shapes.push_back(read_shape(n, n.attrs["shape"]));
    } else {
      for (const Node& c : n.shapes) {
        check_attrs(c, {"type", "size", "radius", "length", "pos", "rpy_deg", "yaw_deg", "quat"});
        Shape s = read_shape(c, require(c, "type"));
        s.offset = read_pose(c);
        o.shapes.push_back(s);
      }
    }
    if (!has_shape_attr)
      for (const char* k : {"size", "radius", "length"})
        if (n.attrs.count(k))
          fail(n.attrs[k].origin,
               "a composite takes its dimensions on its <shape> children, not '" + std::string(k) + "'");
    if (!is_template) o.pose = read_pose(n);
    const bool has_mass = n.attrs.count("mass"), has_density = n.attrs.count("density");
    if (has_mass == has_density) {
      if (!is_template || has_mass)
        fail(n.origin, "<" + n.tag + " name=\"" + name + "\"> needs exactly one of 'mass' (kg) and 'density' (kg/m^3)");
    }
    if (has_mass) {
      o.mass = numbers(n.attrs["mass"], "mass", 1, "kilograms")[0];
      if (!(o.mass > 0))
        fail(n.attrs["mass"].origin, "'mass' must be positive (kg), got '" + n.attrs["mass"].value + "'");
    }
    if (has_density) {
      o.density = numbers(n.attrs["density"], "density", 1, "kg/m^3")[0];
      if (!(o.density > 0))
        fail(n.attrs["density"].origin, "'density' must be positive (kg/m^3), got '" + n.attrs["density"].value + "'");
    }
    if (n.attrs.count("friction")) {
      o.friction = numbers(n.attrs["friction"], "friction", 1, "a Coulomb coefficient")[0];
      if (o.friction < 0) fail(n.attrs["friction"].origin, "'friction' must be >= 0");
    }
    if (n.attrs.count("fixed")) {
      const Attr& f = n.attrs["fixed"];
      if (f.value == "true")
        o.fixed = true;
      else if (f.value == "false")
        o.fixed = false;
      else
        fail(f.origin, "'fixed' must be true or false, got '" + f.value + "'");
    }
    if (n.attrs.count("color")) {
      const auto v = numbers(n.attrs["color"], "color", 3, "r g b in [0, 1]");
      for (double c : v)
        if (c < 0 || c > 1) fail(n.attrs["color"].origin, "'color' must be 3 numbers in [0, 1]");
      o.color = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    if (!is_template) {
      try {
        o.validate();
      } catch (const std::invalid_argument& e) {
        fail(n.origin, e.what());
      }
    }
    return o;
  }

  void read_physics(const Node& n) {
    check_attrs(n, {"gravity", "control_step", "substeps", "solver_iterations", "erp", "cfm", "contact_erp",
                    "contact_cfm", "ground_friction", "max_contacts", "penetration_tolerance", "max_linear_speed",
                    "max_angular_speed", "seed"});
    PhysicsConfig& p = spec_.physics;
    if (auto it = n.attrs.find("gravity"); it != n.attrs.end()) {
      const auto v = numbers(it->second, "gravity", 3, "x y z in m/s^2");
      p.gravity = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    auto integer = [&](const char* k, int& out) {
      auto it = n.attrs.find(k);
      if (it == n.attrs.end()) return;
      const double v = numbers(it->second, k, 1, "an integer")[0];
      if (v != std::floor(v))
        fail(it->second.origin, std::string("'") + k + "' must be an integer, got '" + it->second.value + "'");
      // Beyond int's range the value is out of every field's range: validate() below names the range.
      out = static_cast<int>(std::clamp(v, -2147483647.0, 2147483647.0));
    };
    p.control_step = number(n, "control_step", p.control_step);
    integer("substeps", p.substeps);
    integer("solver_iterations", p.solver_iterations);
    p.erp = number(n, "erp", p.erp);
    p.cfm = number(n, "cfm", p.cfm);
    p.contact_erp = number(n, "contact_erp", p.contact_erp);
    p.contact_cfm = number(n, "contact_cfm", p.contact_cfm);
    p.ground_friction = number(n, "ground_friction", p.ground_friction);
    integer("max_contacts", p.max_contacts);
    p.penetration_tolerance = number(n, "penetration_tolerance", p.penetration_tolerance);
    p.max_linear_speed = number(n, "max_linear_speed", p.max_linear_speed);
    p.max_angular_speed = number(n, "max_angular_speed", p.max_angular_speed);
    if (auto it = n.attrs.find("seed"); it != n.attrs.end()) {
      const double v = numbers(it->second, "seed", 1, "an integer in [0, 2^32)")[0];
      if (v != std::floor(v) || v < 0 || v > 4294967295.0)
        fail(it->second.origin, "'seed' must be an integer in [0, 2^32)");
      p.seed = static_cast<std::uint32_t>(v);
    }
    try {
      p.validate();
    } catch (const std::invalid_argument& e) {
      fail(n.origin, e.what());
    }
  }

  XmlLimits limits_;
  fs::path root_;
  WorldSpec spec_;
  std::map<std::string, Node> templates_;
  std::set<std::string> names_;
  std::vector<std::string> stack_;
};

std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string exact3(const Eigen::Vector3d& v) { return exact(v.x()) + " " + exact(v.y()) + " " + exact(v.z()); }

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\n':
        out += "&#10;";
        break;
      case '\r':
        out += "&#13;";
        break;
      case '\t':
        out += "&#9;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string pose_attrs(const Pose& p) {
  const auto& q = p.orientation;
  return " pos=\"" + exact3(p.position) + "\" quat=\"" + exact(q.w()) + " " + exact(q.x()) + " " + exact(q.y()) + " " +
         exact(q.z()) + "\"";
}

std::string dims_attrs(const Shape& s) {
  switch (s.type) {
    case ShapeType::Box:
      return " size=\"" + exact3(s.dims) + "\"";
    case ShapeType::Sphere:
      return " radius=\"" + exact(s.dims[0]) + "\"";
    default:
      return " radius=\"" + exact(s.dims[0]) + "\" length=\"" + exact(s.dims[1]) + "\"";
  }
}

}  // namespace

WorldSpec parse_world_xml(const std::string& text, const std::string& path, const XmlLimits& limits) {
  std::error_code ec;
  const fs::path root = fs::weakly_canonical(fs::absolute(fs::path(path), ec).parent_path(), ec);
  if (ec) throw WorldFormatError(path + ":0: cannot resolve the world's folder (" + ec.message() + ")");
  Reader reader(limits, root);
  return reader.read_top(text, path);
}

WorldSpec load_world_xml(const std::string& path, const XmlLimits& limits) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) throw WorldFormatError(path + ": cannot read the world file (" + ec.message() + ")");
  if (size > limits.max_file_bytes)
    throw WorldFormatError(path + ":0: file is " + std::to_string(size) + " bytes, over the limit of " +
                           std::to_string(limits.max_file_bytes));
  std::ifstream in(path, std::ios::binary);
  std::stringstream buf;
  buf << in.rdbuf();
  return parse_world_xml(buf.str(), path, limits);
}

std::string world_to_xml(const WorldSpec& spec) {
  const PhysicsConfig& p = spec.physics;
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n<world version=\"1\">\n";
  out << "  <physics gravity=\"" << exact3(p.gravity) << "\" control_step=\"" << exact(p.control_step)
      << "\" substeps=\"" << p.substeps << "\" solver_iterations=\"" << p.solver_iterations << "\" erp=\""
      << exact(p.erp) << "\" cfm=\"" << exact(p.cfm) << "\" contact_erp=\"" << exact(p.contact_erp)
      << "\" contact_cfm=\"" << exact(p.contact_cfm) << "\" ground_friction=\"" << exact(p.ground_friction)
      << "\" max_contacts=\"" << p.max_contacts << "\" penetration_tolerance=\"" << exact(p.penetration_tolerance)
      << "\" max_linear_speed=\"" << exact(p.max_linear_speed) << "\" max_angular_speed=\""
      << exact(p.max_angular_speed) << "\" seed=\"" << p.seed << "\"/>\n";
  if (spec.robot)
    out << "  <robot x=\"" << exact(spec.robot->x) << "\" y=\"" << exact(spec.robot->y) << "\" yaw=\""
        << exact(spec.robot->yaw) << "\"/>\n";
  for (const ObjectSpec& o : spec.objects) {
    out << "  <object name=\"" << escape(o.name) << "\"";
    if (!o.label.empty()) out << " label=\"" << escape(o.label) << "\"";
    const bool basic = o.shapes.size() == 1 && o.shapes[0].offset == Pose{};
    if (basic) out << " shape=\"" << shape_type_name(o.shapes[0].type) << "\"" << dims_attrs(o.shapes[0]);
    out << pose_attrs(o.pose);
    if (o.mass > 0)
      out << " mass=\"" << exact(o.mass) << "\"";
    else
      out << " density=\"" << exact(o.density) << "\"";
    out << " friction=\"" << exact(o.friction) << "\" fixed=\"" << (o.fixed ? "true" : "false") << "\" color=\""
        << exact3(o.color) << "\"";
    if (basic) {
      out << "/>\n";
      continue;
    }
    out << ">\n";
    for (const Shape& s : o.shapes)
      out << "    <shape type=\"" << shape_type_name(s.type) << "\"" << dims_attrs(s) << pose_attrs(s.offset) << "/>\n";
    out << "  </object>\n";
  }
  out << "</world>\n";
  return out.str();
}

void save_world_xml(const WorldSpec& spec, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write the world file '" + path + "'");
  out << world_to_xml(spec);
  if (!out) throw std::runtime_error("writing the world file '" + path + "' failed");
}

// ---------------------------------------------------------------- equality

bool operator==(const Pose& a, const Pose& b) {
  return a.position == b.position && a.orientation.coeffs() == b.orientation.coeffs();
}
bool operator==(const Shape& a, const Shape& b) { return a.type == b.type && a.dims == b.dims && a.offset == b.offset; }
bool operator==(const ObjectSpec& a, const ObjectSpec& b) {
  return a.name == b.name && a.label == b.label && a.shapes == b.shapes && a.pose == b.pose && a.mass == b.mass &&
         a.density == b.density && a.friction == b.friction && a.fixed == b.fixed && a.color == b.color;
}
bool operator==(const PhysicsConfig& a, const PhysicsConfig& b) {
  return a.gravity == b.gravity && a.control_step == b.control_step && a.substeps == b.substeps &&
         a.solver_iterations == b.solver_iterations && a.erp == b.erp && a.cfm == b.cfm &&
         a.contact_erp == b.contact_erp && a.contact_cfm == b.contact_cfm && a.ground_friction == b.ground_friction &&
         a.max_contacts == b.max_contacts && a.penetration_tolerance == b.penetration_tolerance &&
         a.max_linear_speed == b.max_linear_speed && a.max_angular_speed == b.max_angular_speed && a.seed == b.seed;
}
bool operator==(const WorldSpec& a, const WorldSpec& b) {
  const bool robots =
      a.robot.has_value() == b.robot.has_value() &&
      (!a.robot || (a.robot->x == b.robot->x && a.robot->y == b.robot->y && a.robot->yaw == b.robot->yaw));
  return robots && a.physics == b.physics && a.objects == b.objects;
}

}  // namespace afford
