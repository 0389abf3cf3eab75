# Settings the hockey cell's nodes must agree on.
/**:
  ros__parameters:
    table: hockey/table.yaml   # the table file every node reads (simulator, players, vision's markers are on it)
