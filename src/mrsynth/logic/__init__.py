"""The formula language: the AST of GR(1) formulas (:mod:`.ast`) and the task-file formula parser
(:mod:`.formula`, grammar in ``formula.lark``)."""
