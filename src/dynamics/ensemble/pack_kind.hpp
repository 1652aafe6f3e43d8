#pragma once
// The kind every lane of one SIMD pack shares (with a rod or without, a point absorber, the
// joints' motion): the register runs one branch of the model for all its lanes. Both models'
// packs (ExactLanePack, PaperLanePack) hold their kind here, under one rule: a lane of another kind
// may take the pack only once no other lane uses it, so a batch's bare-arm reference run first
// holds the register only as long as it runs.
namespace absorber::detail::ensemble {

template <class Kind>
class PackKind {
 public:
  // Whether a lane of kind k may use the pack. reset: no other lane uses it now (always so for
  // the first lane packed), and the pack takes k. Else k must be the pack's kind; false: another
  // lane holds the pack with another kind, and this lane's slopes come one by one.
  bool admit(const Kind& k, bool reset) {
    if (reset) kind_ = k;
    return k == kind_;
  }
  const Kind& get() const { return kind_; }

 private:
  Kind kind_{};
};

}  // namespace absorber::detail::ensemble
