"""Agents for arm6r-gym (``arm6r_gym.agents``): the planner-only reference policy, SB3
training and evaluation."""

from arm6r_gym.agents.planner import PlannerPolicy

__all__ = ["PlannerPolicy"]
