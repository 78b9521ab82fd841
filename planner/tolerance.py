"""VAL's tolerance, the one separation every layer speaks of.

VAL (``Validate -t``, default 0.01) treats events closer than a tenth of it
as one happening and checks duration constraints within it; the scheduler
separates interfering happenings by it, the validator mirrors VAL with it,
and the search's schedule (``GAConfig.epsilon``) and the command line's
``--tolerance`` default to it.  It sits below every layer because the
genetic planner's vocabulary and the plans layer, which do not import each
other, both need it, and the command line reads it before it imports
anything heavy.  The tolerances of numbers and times (rounding, not
separations) are :data:`planner.grounding.semantics.NUMERIC_TOLERANCE` and
:data:`~planner.grounding.semantics.TIME_TOLERANCE`.
"""

#: VAL's default tolerance (``Validate -t``), in plan time units
VAL_TOLERANCE = 0.01
