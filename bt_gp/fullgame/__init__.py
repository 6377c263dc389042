"""BTs that play the full game (``Config.primitives = "fullgame"``): every Blue unit, buildings included, ticks one
tree over the paper's terminals and the economy's (``bt_gp.trees.nodes.FULLGAME_TERMINALS``), its orders given
through the AbstractionLayerAI as MicroRTS's own AIs give them, against a MicroRTS AI.

- ``context``: the full-game context vector (the paper's, and a bit per full-game terminal);
- ``orders``: the actuators as abstract actions (the engine's Harvest, Train and Build helpers);
- ``episode``: the episode loop, compiled in one call or stepped through the ``engine.game.Game`` API;
- ``evaluation``: the full-game fitness.
"""
