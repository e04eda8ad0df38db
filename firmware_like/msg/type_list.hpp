// A compile-time list of message types, so the catalog can be named without this folder
// depending on the kernel (DESIGN.md section 2: msg depends on nothing of ours).
#pragma once

namespace traverse::msg {

template <class... T>
struct TypeList {};

}  // namespace traverse::msg
