// --set overrides: "KEY=VALUE" with a dotted KEY, applied to the scene JSON before it is read.
#include "core/scene.h"

#include "core/error.h"
#include "core/json_reader.h"

#include <string>
#include <vector>

namespace btf {

using nlohmann::json;

void applyOverride(json& doc, const std::string& assignment) {
    const std::string where = "override '" + assignment + "'";
    const size_t eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0) throw Error(where + ": expected KEY=VALUE");
    const std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
    std::vector<std::string> parts;
    for (size_t start = 0;;) {
        const size_t dot = key.find('.', start);
        parts.push_back(
            key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
        if (parts.back().empty()) throw Error(where + ": empty part in key '" + key + "'");
        if (dot == std::string::npos) break;
        start = dot + 1;
    }
    // VALUE is JSON when it parses as JSON (16, true, [8,2,2], {"value": [1]}), else a string.
    json value = parseJson(text, where);
    if (value.is_discarded()) value = text;

    json* node = &doc;
    std::string path;
    for (size_t k = 0; k < parts.size(); ++k) {
        const std::string& part = parts[k];
        if (node->is_null()) *node = json::object();
        if (node->is_array()) {
            const bool index = allDigits(part) && part.size() < 9;
            if (!index || std::stoul(part) >= node->size())
                throw Error(where + ": '" + path + "' has no element " + part);
            node = &(*node)[std::stoul(part)];
        } else if (node->is_object()) {
            node = &(*node)[part];
        } else {
            throw Error(where + ": '" + path + "' is " + node->dump() + ", not an object");
        }
        path = joinKey(path, part);
    }
    *node = value;
}

}  // namespace btf
