// Layout files: JSON reading and writing (docs/model.md §1.2) and folders of
// layouts. Validation is the core's (hrc/impl/layout_inl.hpp).

#include "hrc/io/layout_json.hpp"

#include "hrc/error.hpp"
#include "hrc/text.hpp"
#include "layout_doc.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace hrc {
namespace {

using nlohmann::json;

/// A JSON value as it goes into a one-line message: ASCII, at most 80 characters.
std::string shown(const json& value) {
    const std::string text = value.dump(-1, ' ', true, json::error_handler_t::replace);
    return text.size() <= 80 ? text : text.substr(0, 77) + "...";
}

/// "line L, column C" of byte `offset` (1-based) of `text`.
std::string text_position(std::string_view text, std::size_t offset) {
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i + 1 < offset && i < text.size(); ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
    }
    return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

[[noreturn]] void fail(std::string_view source, const std::string& what) {
    throw InputError(std::string(source) + ": " + what);
}

bool finite(const Vec2& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }

Vec2 read_point(const json& value, std::string_view source, const std::string& key) {
    if (!value.is_array() || value.size() != 2 || !value[0].is_number() || !value[1].is_number())
        fail(source, key + " must be an array of two numbers, got " + shown(value));
    Vec2 p(value[0].get<double>(), value[1].get<double>());
    if (!finite(p)) fail(source, key + " " + shown(value) + " is not finite");
    return p;
}

void reject_unknown_keys(const json& object, std::initializer_list<std::string_view> known,
                         std::string_view source, const std::string& where) {
    for (const auto& item : object.items()) {
        bool ok = false;
        for (auto k : known) ok = ok || item.key() == k;
        if (!ok) fail(source, where + "unknown key " + json_quoted(item.key(), JsonText::ascii));
    }
}

}  // namespace

Layout parse_layout(std::string_view json_text, std::string_view source, std::string_view default_name) {
    json doc;
    try {
        doc = json::parse(json_text);
    } catch (const json::out_of_range& e) {
        // A number too large for a double ("1e999"): the library names it in quotes.
        const std::string what = e.what();
        const auto open = what.find("parsing '"), close = what.rfind('\'');
        const std::string number =
            open != std::string::npos && close > open + 9 ? what.substr(open + 9, close - open - 9) : "";
        fail(source, "not valid JSON: the number " + quoted_excerpt(number) + " is out of range");
    } catch (const json::parse_error& e) {
        // Our own words, not the library's text (which echoes the bytes read, binary ones too).
        if (e.byte > json_text.size())
            fail(source, json_text.find_first_not_of(" \t\r\n") == std::string_view::npos
                             ? "not valid JSON: the file is empty"
                             : "not valid JSON: it ends early (" + text_position(json_text, json_text.size()) + ")");
        const std::size_t from = e.byte > 16 ? e.byte - 16 : 0;
        const std::string_view near = json_text.substr(from, e.byte - from);
        fail(source, "not valid JSON (syntax error at " + text_position(json_text, e.byte) + ", after " +
                         quoted_excerpt(near) + ")");
    } catch (const json::exception&) {
        fail(source, "not valid JSON");
    }
    return detail::layout_from_document(doc, source, default_name);
}

Layout detail::layout_from_document(const json& doc, std::string_view source, std::string_view default_name) {
    if (!doc.is_object()) fail(source, "the top level must be a JSON object, got " + std::string(doc.type_name()));
    reject_unknown_keys(doc, {"name", "human", "robot", "speed", "tasks"}, source, "");

    Layout layout;
    layout.name = std::string(default_name);
    if (doc.contains("name")) {
        if (!doc.at("name").is_string()) fail(source, "name must be a string, got " + shown(doc.at("name")));
        layout.name = doc.at("name").get<std::string>();
    }
    for (const char* key : {"human", "robot", "tasks"})
        if (!doc.contains(key)) fail(source, std::string("missing key \"") + key + "\"");
    layout.human = read_point(doc.at("human"), source, "human");
    layout.robot = read_point(doc.at("robot"), source, "robot");
    if (doc.contains("speed")) {
        const json& s = doc.at("speed");
        if (!s.is_number()) fail(source, "speed must be a number, got " + shown(s));
        layout.speed = s.get<double>();
        if (!(std::isfinite(layout.speed) && layout.speed > 0))
            fail(source, "speed " + shown(s) + " must be a finite number > 0");
    }
    const json& tasks = doc.at("tasks");
    if (!tasks.is_array()) fail(source, "tasks must be an array, got " + shown(tasks));
    for (std::size_t i = 0; i < tasks.size(); ++i) {
        const json& t = tasks[i];
        const std::string where = "tasks[" + std::to_string(i) + "]";
        if (!t.is_object()) fail(source, where + " must be an object, got " + shown(t));
        reject_unknown_keys(t, {"id", "type", "pos"}, source, where + ": ");
        for (const char* key : {"id", "type", "pos"})
            if (!t.contains(key)) fail(source, where + ": missing key \"" + key + "\"");
        Task task;
        if (!t["id"].is_string()) fail(source, where + ".id must be a string, got " + shown(t["id"]));
        task.id = t["id"].get<std::string>();
        const json& type = t["type"];
        try {
            task.kind = parse_task_kind(type.is_string() ? type.get<std::string>() : std::string());
        } catch (const ParameterError&) {
            fail(source, where + ".type " + shown(type) + " must be \"single\" or \"joint\"");
        }
        task.pos = read_point(t["pos"], source, where + ".pos");
        layout.tasks.push_back(std::move(task));
    }
    validate_layout(layout, source);
    return layout;
}

Layout load_layout(const std::filesystem::path& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw InputError(path.string() + ": is a directory, not a layout file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path.string() + ": cannot open file (" + std::strerror(errno) + ")");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw InputError(path.string() + ": read error");
    return parse_layout(text.str(), path.string(), path.stem().string());
}

nlohmann::ordered_json detail::layout_document(const Layout& layout) {
    using ojson = nlohmann::ordered_json;  // keeps the file format's key order
    auto point = [](const Vec2& p) { return ojson::array({p.x(), p.y()}); };
    ojson doc;
    doc["name"] = layout.name;
    doc["human"] = point(layout.human);
    doc["robot"] = point(layout.robot);
    doc["speed"] = layout.speed;
    doc["tasks"] = ojson::array();
    for (const Task& t : layout.tasks) {
        ojson task;
        task["id"] = t.id;
        task["type"] = to_string(t.kind);
        task["pos"] = point(t.pos);
        doc["tasks"].push_back(std::move(task));
    }
    return doc;
}

std::string layout_to_json(const Layout& layout) { return detail::layout_document(layout).dump(2) + "\n"; }

nlohmann::ordered_json detail::layout_page_document(const Layout& layout, bool with_name) {
    using ojson = nlohmann::ordered_json;
    auto point = [](const Vec2& p) { return ojson::array({p.x(), p.y()}); };
    ojson tasks = ojson::array();
    for (const Task& t : layout.tasks) tasks.push_back({{"id", t.id}, {"joint", is_joint(t)}, {"pos", point(t.pos)}});
    ojson doc;
    if (with_name) doc["name"] = layout.name;
    doc["human"] = point(layout.human);
    doc["robot"] = point(layout.robot);
    doc["speed"] = layout.speed;
    doc["tasks"] = std::move(tasks);
    return doc;
}

std::string layout_page_json(const Layout& layout, bool with_name) {
    return detail::layout_page_document(layout, with_name).dump();
}

bool is_layout_metadata(const std::filesystem::path& file) {
    const auto name = file.filename();
    return name == "selection.json" || name == "generation.json";
}

std::vector<NamedLayout> load_layout_dir(const std::filesystem::path& dir) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec))
        throw InputError(dir.string() + ": not a directory of layouts");
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
        if (entry.path().extension() == ".json" && entry.is_regular_file() && !is_layout_metadata(entry.path()))
            files.push_back(entry.path());
    if (ec) throw InputError(dir.string() + ": cannot list: " + ec.message());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw InputError(dir.string() + ": no *.json layout files");
    std::vector<NamedLayout> out;
    for (const auto& f : files) out.push_back({f.stem().string(), load_layout(f)});
    return out;
}

}  // namespace hrc
