"""The renderer's core: prepared draws (:mod:`.table`), frames and their API
(:mod:`.frame`), the feature protocol (:mod:`.feature`), per-pass GL state
(:mod:`.state`) and texture units (:mod:`.units`). No technique lives here."""
