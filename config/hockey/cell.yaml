# Settings the hockey cell's nodes must agree on.
/**:
  ros__parameters:
    table: hockey/table.yaml   # the table file every node reads (simulator, players, vision's markers are on it)
    side_limit_s: 15.0         # a puck on one half this long is re-served by the other player (simulator's rules, referee)
