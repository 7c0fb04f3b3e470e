// Chains of operations read as one left fold. A built-in operation of two or more inputs folds
// left over them (acc = op(acc, input i)), so a node whose first input is another such node
// continues that node's fold: a chain of binary unions thousands deep, as scenes are often
// exported, is one n-ary fold with a step per link, computing the same function to the bit (the
// same operations on the same values in the same order; a smooth union's left-deep chain is
// exactly its n-ary left fold). Every walker of the graph (the generator, the generic program,
// the CPU evaluator, bounds, validate_scene's depth) walks such a chain in a loop, so its length
// costs no stack, and the graph's depth (limits::kMaxGraphDepth) does not count its links.
#pragma once

#include <vector>

#include "procsdf/scene.h"

namespace procsdf {

// Whether `node` of `type` folds left over its inputs: a built-in operation with two inputs or
// more (a one-input union applies its function once, like round).
inline bool is_fold_link(const NodeType* type, const Node& node) {
  return type && type->category == NodeCategory::Operation && !type->custom && type->max_inputs != 1 &&
         node.inputs.size() >= 2;
}

// The chain of fold links from `top` down its first inputs: `links` from the innermost to `top`,
// and `first`, the innermost's first input (the fold's first value). `is_link(i)` says whether
// node i continues the chain (a fold link not already evaluated, for a walker that memoises);
// `first_input(i)` is node i's first input's index.
struct FoldChain {
  int first = -1;
  std::vector<int> links;
};

template <class IsLink, class FirstInput>
FoldChain fold_chain(int top, IsLink&& is_link, FirstInput&& first_input) {
  FoldChain chain;
  int cursor = top;
  while (true) {
    chain.links.push_back(cursor);
    const int next = first_input(cursor);
    if (next < 0 || !is_link(next)) {
      chain.first = next;
      break;
    }
    cursor = next;
  }
  std::vector<int>(chain.links.rbegin(), chain.links.rend()).swap(chain.links);
  return chain;
}

}  // namespace procsdf
